"""Percepts: what the perceptual system reports in one cycle, validated on arrival.

A percept is a structured collection of measurements assumed to come from one physical
object (seed 001, Section 3.1). It carries no ground-truth identity: its ``id`` is only
valid within one perception cycle, so nothing may use it to recognise an object later.

Bad-input policy: a non-finite attribute value or an invalid covariance makes the
``Percept`` constructor raise :class:`InvalidPerceptError`. Code that receives raw
records from a sensor and prefers to keep going calls :func:`percepts_from_records` with
``on_invalid="drop"``: bad records are dropped, counted and explained, and never
matched; nothing already anchored is touched.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal, Union

import numpy as np

#: A percept attribute value: a number, a numeric vector, or a class label.
AttributeValue = Union[float, np.ndarray, str]  # noqa: UP007 (a runtime alias on 3.10)

#: The conventional name of the spatial attribute (robot or world frame, metres).
POSITION = "position"

#: Relative tolerance for the symmetry check of covariances.
SYMMETRY_RTOL = 1e-9


class InvalidPerceptError(ValueError):
    """A percept (or a covariance) that must not be matched."""


def validate_covariance(
    cov: Any, dim: int | None = None, name: str = "covariance"
) -> np.ndarray:
    """Check that ``cov`` is a finite, symmetric, positive-definite square matrix.

    Args:
        cov: The candidate matrix.
        dim: The required size, or None to accept any size.
        name: What to call the matrix in error messages.

    Returns:
        The matrix as a read-only float array.

    Raises:
        InvalidPerceptError: If the matrix is not square, has the wrong size, holds
            non-finite values, is not symmetric or is not positive definite.

    >>> validate_covariance([[1.0, 0.0], [0.0, 2.0]]).shape
    (2, 2)
    >>> validate_covariance([[1.0, 2.0], [2.0, 1.0]])
    Traceback (most recent call last):
    ...
    anchoring.percept.InvalidPerceptError: covariance is not positive definite
    """
    matrix = np.array(cov, dtype=float)
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise InvalidPerceptError(f"{name} must be a square matrix, got {matrix.shape}")
    if dim is not None and matrix.shape[0] != dim:
        raise InvalidPerceptError(
            f"{name} must be {dim}x{dim} to match its value, got {matrix.shape}"
        )
    if not np.all(np.isfinite(matrix)):
        raise InvalidPerceptError(f"{name} holds NaN or infinite values")
    scale = max(float(np.max(np.abs(matrix))), 1e-300)
    if not np.allclose(matrix, matrix.T, rtol=0.0, atol=SYMMETRY_RTOL * scale):
        raise InvalidPerceptError(f"{name} is not symmetric")
    try:
        np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        raise InvalidPerceptError(f"{name} is not positive definite") from None
    matrix = (matrix + matrix.T) / 2.0  # remove rounding asymmetry once, here
    matrix.setflags(write=False)
    return matrix


def _freeze_value(name: str, value: Any) -> AttributeValue:
    """Return ``value`` as an immutable attribute value, or raise naming ``name``."""
    if isinstance(value, str):
        if not value:
            raise InvalidPerceptError(f"attribute {name!r} is an empty label")
        return value
    if isinstance(value, bool):
        raise InvalidPerceptError(
            f"attribute {name!r} is a bool; use 0.0/1.0 or a label"
        )
    array = np.array(value, dtype=float)
    if array.ndim > 1:
        raise InvalidPerceptError(
            f"attribute {name!r} must be a number or a vector, got shape {array.shape}"
        )
    if not np.all(np.isfinite(array)):
        raise InvalidPerceptError(f"attribute {name!r} holds NaN or infinite values")
    if array.ndim == 0:
        return float(array)
    if array.size == 0:
        raise InvalidPerceptError(f"attribute {name!r} is an empty vector")
    array.setflags(write=False)
    return array


@dataclass(frozen=True, slots=True, eq=False)
class Percept:
    """One percept of one perception cycle (compared by identity, like a sensor event).

    Attributes:
        id: Identifier valid only within its perception cycle.
        sensor: Name of the sensor that produced the percept.
        timestamp: Acquisition time in seconds.
        attributes: Attribute name -> value (float, vector or class label).
        covariances: Attribute name -> measurement covariance of a numeric value
            (a vector of size k needs a k x k matrix; a number needs 1 x 1).
    """

    id: str
    sensor: str
    timestamp: float
    attributes: Mapping[str, AttributeValue]
    covariances: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise InvalidPerceptError(
                f"percept id must be a non-empty string: {self.id!r}"
            )
        if not isinstance(self.sensor, str) or not self.sensor:
            raise InvalidPerceptError(
                f"percept {self.id}: sensor must be a non-empty name"
            )
        if not np.isfinite(self.timestamp):
            raise InvalidPerceptError(f"percept {self.id}: timestamp is not finite")
        if not self.attributes:
            raise InvalidPerceptError(f"percept {self.id}: has no attributes")
        frozen: dict[str, AttributeValue] = {}
        for name, value in self.attributes.items():
            if not isinstance(name, str) or not name:
                raise InvalidPerceptError(
                    f"percept {self.id}: bad attribute name {name!r}"
                )
            try:
                frozen[name] = _freeze_value(name, value)
            except InvalidPerceptError as error:
                raise InvalidPerceptError(f"percept {self.id}: {error}") from None
        covs: dict[str, np.ndarray] = {}
        for name, cov in self.covariances.items():
            if name not in frozen:
                raise InvalidPerceptError(
                    f"percept {self.id}: covariance for unknown attribute {name!r}"
                )
            value = frozen[name]
            if isinstance(value, str):
                raise InvalidPerceptError(
                    f"percept {self.id}: label attribute {name!r} "
                    "cannot have a covariance"
                )
            dim = 1 if isinstance(value, float) else value.size
            try:
                covs[name] = validate_covariance(cov, dim, f"covariance of {name!r}")
            except InvalidPerceptError as error:
                raise InvalidPerceptError(f"percept {self.id}: {error}") from None
        object.__setattr__(self, "timestamp", float(self.timestamp))
        object.__setattr__(self, "attributes", MappingProxyType(frozen))
        object.__setattr__(self, "covariances", MappingProxyType(covs))

    def position(self, name: str = POSITION) -> np.ndarray | None:
        """Return the spatial attribute ``name`` as a vector, or None if unobserved."""
        value = self.attributes.get(name)
        if value is None or isinstance(value, str) or isinstance(value, float):
            return None
        return value


@dataclass(frozen=True, slots=True)
class Rejection:
    """A raw record that was dropped, and why."""

    index: int
    record_id: str
    reason: str


@dataclass(frozen=True, slots=True)
class PerceptBatch:
    """The valid percepts of one cycle and the records rejected on the way."""

    percepts: tuple[Percept, ...]
    rejected: tuple[Rejection, ...] = ()

    @property
    def dropped(self) -> int:
        """Return how many records were dropped."""
        return len(self.rejected)


def percepts_from_records(
    records: Iterable[Mapping[str, Any]],
    *,
    on_invalid: Literal["raise", "drop"] = "raise",
) -> PerceptBatch:
    """Build percepts from raw records, raising on or dropping the invalid ones.

    Each record has the keys of :class:`Percept` (``id``, ``sensor``, ``timestamp``,
    ``attributes`` and optionally ``covariances``). Ids must be unique in the batch.

    Args:
        records: The raw records of one perception cycle.
        on_invalid: ``"raise"`` stops at the first bad record; ``"drop"`` skips it
            and records a :class:`Rejection`.

    Returns:
        The valid percepts, in input order, and the rejections.

    Raises:
        InvalidPerceptError: If a record is invalid and ``on_invalid == "raise"``, or
            if two valid records share an id.
        ValueError: If ``on_invalid`` is not one of the two policies.
    """
    if on_invalid not in ("raise", "drop"):
        raise ValueError(f"on_invalid must be 'raise' or 'drop', got {on_invalid!r}")
    percepts: list[Percept] = []
    rejected: list[Rejection] = []
    seen: set[str] = set()
    for index, record in enumerate(records):
        record_id = str(record.get("id", f"#{index}"))
        try:
            percept = Percept(
                id=record["id"],
                sensor=record["sensor"],
                timestamp=record["timestamp"],
                attributes=record["attributes"],
                covariances=record.get("covariances", {}),
            )
        except KeyError as error:
            problem = InvalidPerceptError(f"record {record_id}: missing key {error}")
            if on_invalid == "raise":
                raise problem from None
            rejected.append(Rejection(index, record_id, str(problem)))
            continue
        except InvalidPerceptError as error:
            if on_invalid == "raise":
                raise
            rejected.append(Rejection(index, record_id, str(error)))
            continue
        if percept.id in seen:
            raise InvalidPerceptError(
                f"percept id {percept.id!r} appears twice in a cycle"
            )
        seen.add(percept.id)
        percepts.append(percept)
    return PerceptBatch(tuple(percepts), tuple(rejected))


def check_unique_ids(percepts: Iterable[Percept]) -> tuple[Percept, ...]:
    """Return the percepts as a tuple after checking their ids are unique.

    Raises:
        InvalidPerceptError: If an id appears twice, or an item is not a Percept.
    """
    result = tuple(percepts)
    seen: set[str] = set()
    for percept in result:
        if not isinstance(percept, Percept):
            raise InvalidPerceptError(
                f"expected a Percept, got {type(percept).__name__}"
            )
        if percept.id in seen:
            raise InvalidPerceptError(
                f"percept id {percept.id!r} appears twice in a cycle"
            )
        seen.add(percept.id)
    return result
