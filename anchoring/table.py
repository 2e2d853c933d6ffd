"""A columnar view of one cycle's percepts, so matching and gating run vectorised.

Percepts stay the unit of meaning; the table only rearranges their attributes into one
array per attribute (with an ``observed`` mask, because a percept may lack an attribute
that another one has) and their positions into a (P, d) array with (P, d, d)
covariances. Building it is the only per-percept Python loop of an anchoring cycle.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from anchoring.percept import (
    POSITION,
    AttributeValue,
    InvalidPerceptError,
    Percept,
    check_unique_ids,
)


@dataclass(frozen=True, slots=True)
class Column:
    """One attribute over all percepts of a table.

    Attributes:
        values: (P,) floats, (P, k) vectors, or (P,) object array of labels; entries
            of unobserved rows are placeholders (0.0 or ``""``) and never read.
        observed: (P,) bool, True where the percept carries the attribute.
        kind: ``"scalar"``, ``"vector"`` or ``"label"``.
        levels: For labels, the distinct observed labels.
        codes: For labels, (P,) index into ``levels`` (0 where unobserved), so a
            membership is evaluated once per distinct label.
        everywhere: True if every percept carries the attribute.
    """

    values: np.ndarray
    observed: np.ndarray
    kind: str
    levels: np.ndarray | None = None
    codes: np.ndarray | None = None
    everywhere: bool = field(init=False)

    def __post_init__(self) -> None:
        # Matching asks this for every predicate of every cycle: answer it once.
        object.__setattr__(self, "everywhere", bool(self.observed.all()))


@dataclass(frozen=True, slots=True, eq=False)
class PerceptTable:
    """The percepts of one cycle as columns.

    Attributes:
        ids: Percept ids, in row order.
        columns: Attribute name -> :class:`Column`.
        positions: (P, d) spatial attribute (zeros where unobserved).
        position_cov: (P, d, d) measurement covariances of the positions.
        has_position: (P,) bool.
        percepts: The percepts themselves, in row order (empty for synthetic tables).
    """

    ids: tuple[str, ...]
    columns: Mapping[str, Column]
    positions: np.ndarray
    position_cov: np.ndarray
    has_position: np.ndarray
    percepts: tuple[Percept, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.ids)
        if self.positions.ndim != 2 or self.positions.shape[0] != n:
            raise ValueError(f"positions must be ({n}, d), got {self.positions.shape}")
        d = self.positions.shape[1]
        if self.position_cov.shape != (n, d, d):
            raise ValueError(f"position_cov must be ({n}, {d}, {d})")
        if self.has_position.shape != (n,):
            raise ValueError(f"has_position must be ({n},)")
        for name, column in self.columns.items():
            if column.values.shape[0] != n or column.observed.shape != (n,):
                raise ValueError(f"column {name!r} does not have {n} rows")

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def dim(self) -> int:
        """Return the spatial dimension (2 or 3; 0 if no percept has a position)."""
        return int(self.positions.shape[1])

    def column(self, name: str) -> Column | None:
        """Return the column of attribute ``name``, or None if no percept has it."""
        return self.columns.get(name)

    @classmethod
    def from_percepts(
        cls,
        percepts: Sequence[Percept],
        *,
        position: str = POSITION,
        default_position_std: float = 0.05,
    ) -> PerceptTable:
        """Build the table of ``percepts``.

        Args:
            percepts: The percepts of one cycle (unique ids).
            position: Name of the spatial attribute.
            default_position_std: Standard deviation (m) per axis assumed for a
                position that arrives without a covariance.

        Raises:
            InvalidPerceptError: On duplicate ids, on positions of different
                dimensions, on an attribute that is a label in one percept and a
                number in another, or on vectors of one attribute with different sizes.
        """
        percepts = check_unique_ids(percepts)
        if not default_position_std > 0:
            raise ValueError("default_position_std must be positive")
        n = len(percepts)
        # One pass gathering (rows, values) per attribute; the kind checks then run
        # per column, not per value.
        raw: dict[str, tuple[list[int], list[AttributeValue]]] = {}
        for row, percept in enumerate(percepts):
            for name, value in percept.attributes.items():
                entry = raw.get(name)
                if entry is None:
                    raw[name] = entry = ([], [])
                entry[0].append(row)
                entry[1].append(value)
        d = 0
        if position in raw:
            rows, values = raw[position]
            if not all(issubclass(k, np.ndarray) for k in set(map(type, values))):
                for row, value in zip(rows, values, strict=True):
                    if isinstance(value, (str, float)):
                        raise InvalidPerceptError(
                            f"percept {percepts[row].id}: {position!r} must be a "
                            "2D/3D vector"
                        )
            dims = {value.size for value in values}  # type: ignore[union-attr]
            if len(dims) > 1:
                raise InvalidPerceptError(
                    f"positions of mixed dimensions {sorted(dims)}"
                )
            d = dims.pop()
        if d not in (0, 2, 3):
            raise InvalidPerceptError(f"positions must be 2D or 3D, got {d}D")
        columns = {
            name: _column(name, rows, values, n) for name, (rows, values) in raw.items()
        }
        positions = np.zeros((n, d))
        cov = np.broadcast_to(np.eye(d) * default_position_std**2, (n, d, d)).copy()
        has = np.zeros(n, dtype=bool)
        if d:
            col = columns[position]
            positions[col.observed] = col.values[col.observed]
            has = col.observed.copy()
            given = [
                (row, c)
                for row, percept in enumerate(percepts)
                if (c := percept.covariances.get(position)) is not None
            ]
            if given:
                cov[[row for row, _ in given]] = [c for _, c in given]
        return cls(
            tuple(p.id for p in percepts), columns, positions, cov, has, percepts
        )


def _column(name: str, rows: list[int], values: list[AttributeValue], n: int) -> Column:
    """Stack one attribute's values into a column, checking they agree in kind.

    Percepts hold only non-empty labels, floats and 1-D float arrays (see
    :class:`anchoring.percept.Percept`), so the kind of a value is its type.
    """
    observed = np.zeros(n, dtype=bool)
    observed[rows] = True
    kinds = set(map(type, values))  # a few types: checked per type, not per value
    if all(issubclass(kind, float) for kind in kinds):
        column = np.zeros(n)
        column[rows] = values
        return Column(column, observed, "scalar")
    if all(issubclass(kind, np.ndarray) for kind in kinds):
        sizes = {v.size for v in values}  # type: ignore[union-attr]
        if len(sizes) != 1:
            raise InvalidPerceptError(
                f"attribute {name!r} has vectors of sizes {sorted(sizes)}"
            )
        column = np.zeros((n, sizes.pop()))
        column[rows] = values
        return Column(column, observed, "vector")
    if not all(issubclass(kind, str) for kind in kinds):
        raise _mixed(name, values)
    labels = [str(v) for v in values]
    column = np.full(n, "", dtype=object)
    column[rows] = labels
    index: dict[str, int] = {}
    codes = np.zeros(n, dtype=int)
    codes[rows] = [index.setdefault(v, len(index)) for v in labels]
    levels = np.array(list(index), dtype=object)
    return Column(column, observed, "label", levels, codes)


def _mixed(name: str, values: list[AttributeValue]) -> InvalidPerceptError:
    """Return the error for an attribute whose values are of several kinds."""
    if any(isinstance(v, str) for v in values):
        return InvalidPerceptError(f"attribute {name!r} mixes labels and numbers")
    if isinstance(values[0], float):
        return InvalidPerceptError(f"attribute {name!r} mixes numbers and vectors")
    sizes = sorted({np.size(v) for v in values})
    return InvalidPerceptError(f"attribute {name!r} has vectors of sizes {sizes}")
