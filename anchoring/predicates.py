"""The predicate grounding relation g as fuzzy membership functions over attributes.

Seed 001 (Section 3.1, footnote 1 and Section 5.2) grounds unary predicates such as
``small`` or ``red`` in measured attribute values, fuzzily, and notes that the meaning
is context dependent ("red" for wine is not "red" for a suitcase). Here each predicate
is grounded by a :class:`PredicateGrounding` (an attribute, an optional vector
component and a membership function) registered in a :class:`Grounding` under
``(predicate, object_type)``; ``object_type=None`` is the default for the predicate.

Every membership function maps an array of attribute values to degrees in [0, 1] in
one vectorised call, so the same code serves one percept and a thousand.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Protocol

import numpy as np


class UnknownPredicateError(KeyError):
    """A description uses a predicate that has no grounding."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "unknown predicate"


def trapezoid(x: np.ndarray, a: float, b: float, c: float, d: float) -> np.ndarray:
    """Return the trapezoidal membership of ``x``: 0 up to a, 1 on [b, c], 0 from d.

    Args:
        x: Values.
        a: Left foot.
        b: Left shoulder (``a == b`` gives a vertical left edge).
        c: Right shoulder.
        d: Right foot (``a <= b <= c <= d``).

    Returns:
        Degrees in [0, 1], same shape as ``x``.

    >>> trapezoid(np.array([0.0, 1.5, 2.5, 3.5, 5.0]), 1.0, 2.0, 3.0, 4.0).tolist()
    [0.0, 0.5, 1.0, 0.5, 0.0]
    """
    x = np.asarray(x, dtype=float)
    if _sloped(a, b) and _sloped(c, d):
        # piecewise linear through (a, 0), (b, 1), (c, 1), (d, 0): one C loop
        return np.interp(x, (a, b, c, d), (0.0, 1.0, 1.0, 0.0))
    # rising edge (x - a)/(b - a); an edge narrower than rounding is a vertical step
    rise = np.where(x >= b, 1.0, (x - a) / (b - a) if _sloped(a, b) else 0.0)
    # falling edge (d - x)/(d - c)
    fall = np.where(x <= c, 1.0, (d - x) / (d - c) if _sloped(c, d) else 0.0)
    return np.maximum(np.minimum(rise, fall), 0.0)


def _sloped(lo: float, hi: float) -> bool:
    """Return True if [lo, hi] is wide enough to divide by (else it is a step)."""
    return hi - lo > 1e-12 * max(1.0, abs(lo), abs(hi))


def triangle(x: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    """Return the triangular membership of ``x`` with feet a, c and peak b.

    >>> triangle(np.array([0.0, 0.5, 1.0, 1.5, 2.0]), 0.0, 1.0, 2.0).tolist()
    [0.0, 0.5, 1.0, 0.5, 0.0]
    """
    return trapezoid(x, a, b, b, c)


def gaussian(x: np.ndarray, mean: np.ndarray | float, sigma: float) -> np.ndarray:
    """Return exp(-‖x - mean‖² / (2 sigma²)) for scalars or vectors (last axis).

    >>> float(gaussian(np.array(1.0), 1.0, 0.5))
    1.0
    >>> round(float(gaussian(np.array([0.0, 1.0]), np.array([0.0, 0.0]), 1.0)), 4)
    0.6065
    """
    delta = np.asarray(x, dtype=float) - np.asarray(mean, dtype=float)
    squared = delta * delta if np.ndim(mean) == 0 else np.sum(delta * delta, axis=-1)
    return np.exp(-squared / (2.0 * sigma * sigma))  # μ = exp(-d² / 2σ²)


class Membership(Protocol):
    """A fuzzy membership function over an array of attribute values."""

    @property
    def kind(self) -> str:
        """Return ``"numeric"`` (float arrays) or ``"label"`` (arrays of strings)."""

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each value, in [0, 1], or NaN where it is unknown.

        NaN is how a membership says it cannot judge a value (a learned grounding
        on a reading unlike its training data); matching then treats the predicate
        as unobserved, not as a degree.
        """


def _check_finite(name: str, *values: float) -> None:
    if not all(np.isfinite(v) for v in values):
        raise ValueError(f"{name}: parameters must be finite, got {values}")


def unwrap_corners(
    name: str, corners: tuple[float, ...], period: float | None
) -> tuple[float, ...]:
    """Return a membership's corners in increasing order, going round a circle.

    Without a period the corners must already be in order. With one (a hue, an
    angle) a corner below the one before it is taken one period further on, as
    often as needed, so an interval may cross the period's start: red hues from
    340 through 360 to 20 degrees are ``(340, 350, 10, 20)``. The corners may
    then span at most one period.

    Args:
        name: The membership's name (for the message).
        corners: Its corners, first foot first.
        period: The period of a circular quantity, or None.

    Returns:
        The corners, each at least the one before it.

    Raises:
        ValueError: If the corners are out of order without a period, or span
            more than one period (or none) with it.

    >>> unwrap_corners("Trapezoid", (340.0, 350.0, 10.0, 20.0), 360.0)
    (340.0, 350.0, 370.0, 380.0)
    >>> unwrap_corners("Trapezoid", (-20.0, -10.0, 10.0, 20.0), 360.0)
    (-20.0, -10.0, 10.0, 20.0)
    """
    _check_finite(name, *corners)
    letters = "abcd"[: len(corners)]
    plain = tuple(float(c) for c in corners)
    if period is None:
        if any(lo > hi for lo, hi in zip(plain, plain[1:], strict=False)):
            raise ValueError(
                f"{name} needs {' <= '.join(letters)}, got {plain} (a circular "
                "quantity such as hue takes a period, and its corners may then "
                "wrap around)"
            )
        return plain
    if not (np.isfinite(period) and period > 0.0):
        raise ValueError(f"{name} period must be positive, got {period}")
    out = [plain[0]]
    for corner in plain[1:]:
        if corner < out[-1]:
            corner += period * float(np.ceil((out[-1] - corner) / period))
        out.append(corner)
    if not 0.0 < out[-1] - out[0] <= period:
        raise ValueError(
            f"{name} corners {plain} must span more than nothing and at most one "
            f"period {period}"
        )
    return tuple(out)


def _wrap(x: np.ndarray, start: float, period: float | None) -> np.ndarray:
    """Map a circular quantity (e.g. hue) into [start, start + period)."""
    if period is None:
        return x
    return start + np.mod(np.asarray(x, dtype=float) - start, period)


@dataclass(frozen=True, slots=True)
class Trapezoid:
    """Trapezoidal membership, optionally on a circular quantity of the given period.

    With a period the corners may wrap around (:func:`unwrap_corners`); they are
    stored unwrapped, each at least the one before it.

    >>> red = Trapezoid(340.0, 350.0, 10.0, 20.0, period=360.0)
    >>> (red.c, red.d), red(np.array([345.0, 0.0, 15.0, 180.0])).tolist()
    ((370.0, 380.0), [0.5, 1.0, 0.5, 0.0])
    """

    a: float
    b: float
    c: float
    d: float
    period: float | None = None
    kind: str = field(default="numeric", init=False)

    def __post_init__(self) -> None:
        corners = unwrap_corners(
            "Trapezoid", (self.a, self.b, self.c, self.d), self.period
        )
        for letter, value in zip("abcd", corners, strict=True):
            object.__setattr__(self, letter, value)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each value."""
        x = _wrap(values, self.a, self.period)
        return trapezoid(x, self.a, self.b, self.c, self.d)


@dataclass(frozen=True, slots=True)
class Triangle:
    """Triangular membership with feet ``a``, ``c`` and peak ``b``.

    With a period the corners may wrap around, as a :class:`Trapezoid`'s.
    """

    a: float
    b: float
    c: float
    period: float | None = None
    kind: str = field(default="numeric", init=False)

    def __post_init__(self) -> None:
        corners = unwrap_corners("Triangle", (self.a, self.b, self.c), self.period)
        if corners[0] == corners[2]:
            raise ValueError(f"Triangle needs a < c, got {corners}")
        for letter, value in zip("abc", corners, strict=True):
            object.__setattr__(self, letter, value)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each value."""
        x = _wrap(values, self.a, self.period)
        return trapezoid(x, self.a, self.b, self.b, self.c)


@dataclass(frozen=True, slots=True)
class Gaussian:
    """Gaussian membership around a scalar or vector prototype (e.g. an odour)."""

    mean: float | tuple[float, ...]
    sigma: float
    kind: str = field(default="numeric", init=False)

    def __post_init__(self) -> None:
        mean = np.asarray(self.mean, dtype=float)
        if mean.ndim > 1 or not np.all(np.isfinite(mean)):
            raise ValueError(
                f"Gaussian mean must be a finite number or vector: {self.mean}"
            )
        if not (np.isfinite(self.sigma) and self.sigma > 0):
            raise ValueError(f"Gaussian sigma must be positive, got {self.sigma}")
        object.__setattr__(
            self, "mean", float(mean) if mean.ndim == 0 else tuple(mean.tolist())
        )

    @property
    def width(self) -> int | None:
        """Return the vector size the prototype expects, or None for a scalar."""
        return None if isinstance(self.mean, float) else len(self.mean)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each value (vectors along the last axis)."""
        return gaussian(values, np.asarray(self.mean), self.sigma)


@dataclass(frozen=True, slots=True)
class Categorical:
    """Membership of class labels: label -> degree, ``default`` for any other label."""

    degrees: Mapping[str, float]
    default: float = 0.0
    kind: str = field(default="label", init=False)

    def __post_init__(self) -> None:
        if not self.degrees:
            raise ValueError("Categorical needs at least one label")
        for label, degree in {**self.degrees, "<default>": self.default}.items():
            if not (0.0 <= degree <= 1.0):
                raise ValueError(
                    f"Categorical degree of {label!r} not in [0, 1]: {degree}"
                )
        object.__setattr__(self, "degrees", MappingProxyType(dict(self.degrees)))

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each label."""
        get = self.degrees.get
        return np.fromiter(
            (get(v, self.default) for v in np.asarray(values, dtype=object).ravel()),
            dtype=float,
            count=np.size(values),
        ).reshape(np.shape(values))


@dataclass(frozen=True, slots=True)
class PredicateGrounding:
    """How one predicate is grounded: attribute, optional component, membership.

    Attributes:
        attribute: The percept attribute the predicate is about (e.g. ``"hsv"``).
        membership: The fuzzy membership function.
        component: For a vector attribute, which component to read (e.g. 0 for hue);
            None to pass the whole value (scalars, labels, vector prototypes).
    """

    attribute: str
    membership: Membership
    component: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.attribute, str) or not self.attribute:
            raise ValueError("a grounding needs a non-empty attribute name")
        if self.component is not None and self.component < 0:
            raise ValueError(f"component must be >= 0, got {self.component}")
        if self.component is not None and self.membership.kind != "numeric":
            raise ValueError("only numeric memberships can read a vector component")

    def degrees(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each value in an array of attribute values.

        Args:
            values: Shape (n,) for scalars and labels, (n, k) for vectors.

        Raises:
            ValueError: If the values do not have the shape the grounding needs.
        """
        if self.membership.kind == "label":
            return self.membership(values)
        return self.membership(self.select(values))

    def select(self, values: np.ndarray) -> np.ndarray:
        """Return the numeric values the membership reads (the component, if any).

        Raises:
            ValueError: If the values do not have the shape the grounding needs.
        """
        values = np.asarray(values, dtype=float)
        if self.component is not None:
            if values.ndim != 2 or values.shape[1] <= self.component:
                raise ValueError(
                    f"attribute {self.attribute!r}: component {self.component} needs "
                    f"vectors of size > {self.component}, got shape {values.shape}"
                )
            values = values[:, self.component]
        width = getattr(self.membership, "width", None)
        if width is not None and (values.ndim != 2 or values.shape[1] != width):
            raise ValueError(
                f"attribute {self.attribute!r}: prototype needs vectors of size "
                f"{width}, "
                f"got shape {values.shape}"
            )
        if width is None and values.ndim != 1:
            raise ValueError(
                f"attribute {self.attribute!r} is a vector; "
                "give the grounding a component"
            )
        return values

    def degree(self, value: object) -> float:
        """Return the degree of one attribute value."""
        if isinstance(value, str):
            return float(self.degrees(np.array([value], dtype=object))[0])
        return float(self.degrees(np.asarray(value, dtype=float)[None, ...])[0])


class Grounding:
    """The registry of predicate groundings, keyed by (predicate, object type).

    A predicate registered with ``object_type=None`` is the default used for every
    object type that has no grounding of its own.

    >>> g = Grounding()
    >>> g.register("small", PredicateGrounding("width", Trapezoid(0, 0, 0.3, 0.5)))
    >>> g.register("small", PredicateGrounding("width", Trapezoid(0, 0, 2, 4)), "truck")
    >>> g.lookup("small", "cup").degree(1.0), g.lookup("small", "truck").degree(1.0)
    (0.0, 1.0)
    """

    def __init__(self) -> None:
        self._table: dict[tuple[str, str | None], PredicateGrounding] = {}
        self._version = 0

    @property
    def version(self) -> int:
        """Return how many groundings were registered (what was resolved may change).

        Caches of resolved descriptions compare it to know they are still valid.
        """
        return self._version

    def register(
        self,
        predicate: str,
        grounding: PredicateGrounding,
        object_type: str | None = None,
    ) -> None:
        """Register ``grounding`` for ``predicate`` (for one object type, or default).

        Raises:
            ValueError: If the key is already registered (replace deliberately by
                building a new registry) or the names are empty.
        """
        if not isinstance(predicate, str) or not predicate:
            raise ValueError("a predicate needs a non-empty name")
        if object_type is not None and (
            not isinstance(object_type, str) or not object_type
        ):
            raise ValueError("object_type must be a non-empty name or None")
        if not isinstance(grounding, PredicateGrounding):
            raise TypeError(
                f"expected a PredicateGrounding, got {type(grounding).__name__}"
            )
        key = (predicate, object_type)
        if key in self._table:
            raise ValueError(
                f"predicate {predicate!r} already grounded for {object_type!r}"
            )
        self._table[key] = grounding
        self._version += 1

    def lookup(
        self, predicate: str, object_type: str | None = None
    ) -> PredicateGrounding:
        """Return the grounding of ``predicate`` for ``object_type`` (or its default).

        Raises:
            UnknownPredicateError: If the predicate has no grounding at all.
        """
        found = self._table.get((predicate, object_type))
        if found is None:
            found = self._table.get((predicate, None))
        if found is None:
            where = "" if object_type is None else f" (object type {object_type!r})"
            raise UnknownPredicateError(
                f"predicate {predicate!r} has no grounding{where}"
            )
        return found

    def __contains__(self, predicate: object) -> bool:
        return any(key[0] == predicate for key in self._table)

    def predicates(self) -> frozenset[str]:
        """Return every predicate that has at least one grounding."""
        return frozenset(key[0] for key in self._table)
