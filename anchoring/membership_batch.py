"""Evaluate many predicate groundings over a percept table with little Python per key.

An anchoring cycle needs the degree of every predicate key of the anchors'
descriptions on every percept, a (K, P) array. Going through
:meth:`~anchoring.predicates.PredicateGrounding.degrees` key by key costs a dozen
Python calls per key (shape checks, wrapping, dispatch), which at a hundred anchors
is a third of the cycle. Keys are therefore grouped once, when the descriptions are
indexed, by the attribute (and component) they read and the family of their
membership, and each group is evaluated with its checks done once:

* trapezoids and triangles: the periodic wrap of all keys in one broadcast, then one
  ``np.interp`` per key;
* Gaussian prototypes of one width: one pass over (keys x percepts x width);
* categorical labels: once per distinct label, then gathered by label code;
* any other membership: on its own, through its ``degrees``.

Each group computes exactly what the membership itself computes (the same numpy
operations, element by element), so the result equals evaluating each key alone,
bit for bit; the tests check that on random groundings and tables.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from anchoring.predicates import (
    Categorical,
    Gaussian,
    PredicateGrounding,
    Trapezoid,
    Triangle,
    trapezoid,
)
from anchoring.table import Column, PerceptTable


@dataclass(frozen=True, slots=True, eq=False)
class KeyGroup:
    """Predicate keys read from one attribute and evaluated together.

    Attributes:
        family: ``"trapezoid"``, ``"gaussian"``, ``"label"`` or ``"single"``.
        keys: The indices of the keys among the plan's keys, ascending.
        entries: The (predicate, grounding) of each key, in the order of ``keys``.
        params: Family parameters: trapezoid ((k, 1) wrap starts and periods, or
            None without a period; then per key its corners and whether both edges
            are sloped); gaussian ((k,) or (k, w) means, (k, 1) 2 sigma²); label
            (per key its degree table, or None to call the membership); empty for
            ``"single"``.
    """

    family: str
    keys: tuple[int, ...]
    entries: tuple[tuple[str, PredicateGrounding], ...]
    params: tuple[Any, ...] = ()

    @property
    def grounding(self) -> PredicateGrounding:
        """Return the grounding of the first key (all read the same attribute)."""
        return self.entries[0][1]


@dataclass(frozen=True, slots=True, eq=False)
class EvaluationPlan:
    """The keys of a description index, grouped for evaluation.

    Attributes:
        n_keys: Number of keys K.
        groups: The groups, ordered by their first key.
    """

    n_keys: int
    groups: tuple[KeyGroup, ...]


def _sloped(lo: float, hi: float) -> bool:
    """Return True if [lo, hi] is wide enough to divide by (as :func:`trapezoid`)."""
    return hi - lo > 1e-12 * max(1.0, abs(lo), abs(hi))


def _corners(membership: object) -> tuple[float, float, float, float, float | None]:
    """Return (a, b, c, d, period) of a trapezoid or triangle (b = c)."""
    if isinstance(membership, Triangle):
        m = membership
        return m.a, m.b, m.b, m.c, m.period
    assert isinstance(membership, Trapezoid)
    t = membership
    return t.a, t.b, t.c, t.d, t.period


def _family(g: PredicateGrounding) -> tuple[str, object]:
    """Return the family of a grounding's membership and what must agree in a group."""
    m = g.membership
    if m.kind == "label":
        return "label", None
    if type(m) in (Trapezoid, Triangle):  # exact types: a subclass may change __call__
        return "trapezoid", _corners(m)[4] is None
    if type(m) is Gaussian:
        return "gaussian", m.width
    return "single", id(m)


def _trapezoid_params(
    entries: Sequence[tuple[str, PredicateGrounding]],
) -> tuple[Any, ...]:
    corners = [_corners(g.membership) for _, g in entries]
    starts = periods = None
    if corners[0][4] is not None:
        starts = np.array([[t[0]] for t in corners], dtype=float)
        periods = np.array([[t[4]] for t in corners], dtype=float)
    shapes = tuple(
        (np.array([a, b, c, d]), _sloped(a, b) and _sloped(c, d))
        for a, b, c, d, _ in corners
    )
    return starts, periods, shapes


def _gaussian_params(
    entries: Sequence[tuple[str, PredicateGrounding]],
) -> tuple[Any, ...]:
    memberships = [cast(Gaussian, g.membership) for _, g in entries]
    means = np.array([m.mean for m in memberships], dtype=np.float64)  # (k,), (k, w)
    sigma = np.array([[m.sigma] for m in memberships], dtype=np.float64)
    return means, 2.0 * sigma * sigma  # as gaussian() computes 2.0 * sigma * sigma


def _label_params(
    entries: Sequence[tuple[str, PredicateGrounding]],
) -> tuple[Any, ...]:
    tables: list[tuple[Any, float] | None] = []
    for _, g in entries:
        m = g.membership
        if type(m) is Categorical:
            tables.append((m.degrees, m.default))
        else:
            tables.append(None)  # another label membership: called on the levels
    return tuple(tables)


def plan_evaluation(keys: Sequence[tuple[str, PredicateGrounding]]) -> EvaluationPlan:
    """Group the (predicate, grounding) keys for :func:`evaluate_plan`.

    >>> plan = plan_evaluation([
    ...     ("small", PredicateGrounding("size", Trapezoid(0, 0, 0.1, 0.2))),
    ...     ("cup", PredicateGrounding("shape", Categorical({"cup": 1.0}))),
    ...     ("large", PredicateGrounding("size", Trapezoid(0.1, 0.2, 1, 2))),
    ... ])
    >>> [(group.family, group.keys) for group in plan.groups]
    [('trapezoid', (0, 2)), ('label', (1,))]
    """
    members: dict[tuple[str, int | None, str, object], list[int]] = {}
    for k, (_, g) in enumerate(keys):
        family, agree = _family(g)
        members.setdefault((g.attribute, g.component, family, agree), []).append(k)
    groups = []
    build = {
        "trapezoid": _trapezoid_params,
        "gaussian": _gaussian_params,
        "label": _label_params,
    }
    for (_, _, family, _), ks in members.items():
        entries = tuple(keys[k] for k in ks)
        params = build[family](entries) if family in build else ()
        groups.append(KeyGroup(family, tuple(ks), entries, params))
    return EvaluationPlan(len(keys), tuple(groups))


def _trapezoids(x: np.ndarray, params: tuple[Any, ...]) -> list[np.ndarray]:
    """Return the degrees of each trapezoid of a group on the values ``x``.

    Exactly what :class:`~anchoring.predicates.Trapezoid` computes: the periodic
    wrap for all keys in one broadcast, then :func:`np.interp` per key (or the
    step formula of :func:`~anchoring.predicates.trapezoid` for a vertical edge).
    """
    starts, periods, shapes = params
    assert isinstance(shapes, tuple)
    if starts is not None:
        wrapped = starts + np.mod(x[None, :] - starts, periods)  # as _wrap does
        rows = list(wrapped)
    else:
        rows = [x] * len(shapes)
    return [
        np.interp(row, corners, _PLATEAU) if sloped else trapezoid(row, *corners)
        for row, (corners, sloped) in zip(rows, shapes, strict=True)
    ]


#: The degrees at the corners a, b, c, d (an array: np.interp converts no tuple).
_PLATEAU = np.array([0.0, 1.0, 1.0, 0.0])


def _gaussians(x: np.ndarray, params: tuple[Any, ...]) -> np.ndarray:
    """Return the (k, m) degrees of k Gaussian prototypes on m values."""
    means, two_sigma2 = params
    assert isinstance(means, np.ndarray) and isinstance(two_sigma2, np.ndarray)
    if means.ndim == 1:
        delta = x[None, :] - means[:, None]
        squared = delta * delta
    else:
        delta = x[None, :, :] - means[:, None, :]
        squared = np.sum(delta * delta, axis=-1)
    return np.exp(-squared / two_sigma2)  # μ = exp(-d² / 2σ²)


def _labels(group: KeyGroup, column: Column) -> np.ndarray:
    """Return the (k, P) degrees of label memberships, once per distinct label."""
    assert column.levels is not None and column.codes is not None
    levels = column.levels.tolist()
    per_level: list[Any] = []
    for (_, g), table in zip(group.entries, group.params, strict=True):
        if table is None:
            per_level.append(g.degrees(column.levels))
        else:
            degrees, default = table
            per_level.append([degrees.get(v, default) for v in levels])
    values = np.array(per_level, dtype=float)[:, column.codes]
    if not column.everywhere:
        values[:, ~column.observed] = 1.0  # neutral where unobserved
    return values


def _check_kind(group: KeyGroup, column: Column) -> None:
    predicate, g = group.entries[0]
    if (column.kind == "label") != (g.membership.kind == "label"):
        raise ValueError(
            f"predicate {predicate!r} cannot read {column.kind} "
            f"attribute {g.attribute!r}"
        )


def evaluate_plan(
    plan: EvaluationPlan, table: PerceptTable
) -> tuple[np.ndarray, np.ndarray]:
    """Return the (K, P) degrees and observed mask of every key on every percept.

    A degree is 1 where the percept does not carry the key's attribute (neutral for
    the possibility) and ``observed`` is False there; the same where the membership
    answered NaN (it does not know the value).

    Raises:
        ValueError: If an attribute has the wrong kind or shape for its predicate
            (naming the first such key).
    """
    n = len(table)
    degrees: list[np.ndarray | None] = [None] * plan.n_keys
    observed: list[np.ndarray | None] = [None] * plan.n_keys
    for group in plan.groups:
        column = table.column(group.grounding.attribute)
        if column is None:
            continue  # nobody carries the attribute: neutral and unobserved
        _check_kind(group, column)
        if group.family == "label":
            rows = list(_labels(group, column))
        else:
            seen = column.values
            if not column.everywhere:
                seen = seen[column.observed]
            if group.family == "single":
                rows = [group.grounding.degrees(seen)] * len(group.keys)
            else:
                x = group.grounding.select(seen)  # the shape checks, once per group
                if group.family == "trapezoid":
                    rows = _trapezoids(x, group.params)
                else:
                    rows = list(_gaussians(x, group.params))
            if not column.everywhere:
                full = np.ones((len(rows), n))  # neutral where unobserved
                full[:, column.observed] = rows
                rows = list(full)
        for k, row in zip(group.keys, rows, strict=True):
            unknown = np.isnan(row)
            if unknown.any():
                # a membership that does not know a value: neutral and unobserved
                degrees[k] = np.where(unknown, 1.0, row)
                observed[k] = column.observed & ~unknown
            else:
                degrees[k], observed[k] = row, column.observed
    if not plan.n_keys:
        return np.ones((0, n)), np.zeros((0, n), dtype=bool)
    ones, nothing = np.ones(n), np.zeros(n, dtype=bool)
    return (
        np.array([ones if r is None else r for r in degrees], dtype=float),
        np.array([nothing if r is None else r for r in observed], dtype=bool),
    )
