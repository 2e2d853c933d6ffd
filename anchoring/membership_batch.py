"""Evaluate many predicate groundings over a percept table in a few array operations.

An anchoring cycle needs the degree of every predicate key of the anchors'
descriptions on every percept, a (K, P) array. Evaluating it key by key costs a
dozen Python calls per key, which at a hundred anchors is most of the cycle. Keys are
therefore grouped once, when the descriptions are indexed, by the attribute (and
component) they read and the family of their membership, and each group is evaluated
in one broadcast pass with its parameters stacked along a first axis:

* trapezoids and triangles (with or without a period): one piecewise-linear pass;
* Gaussian prototypes of one width: one pass over (keys x percepts x width);
* label memberships: once per distinct label, then gathered by label code;
* any other membership: on its own, through its ``degrees``.

The result equals evaluating each key with
:meth:`anchoring.predicates.PredicateGrounding.degrees` (to rounding: a trapezoid edge
is x times the reciprocal slope, as ``np.interp`` computes it), which the tests check
on random groundings and tables.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from anchoring.predicates import Gaussian, PredicateGrounding, Trapezoid, Triangle
from anchoring.table import Column, PerceptTable


@dataclass(frozen=True, slots=True, eq=False)
class KeyGroup:
    """Predicate keys read from one attribute and evaluated together.

    Attributes:
        family: ``"trapezoid"``, ``"gaussian"``, ``"label"`` or ``"single"``.
        keys: (k,) indices of the keys among the plan's keys, ascending.
        entries: The (predicate, grounding) of each key, in the order of ``keys``.
        params: Family parameters stacked over the keys, each (k, 1) or (k, w):
            trapezoid (a, b, c, d, rise slope, fall slope, fall offset, period or
            None); gaussian (means, 2 sigma²); empty for the other families.
    """

    family: str
    keys: np.ndarray
    entries: tuple[tuple[str, PredicateGrounding], ...]
    params: tuple[np.ndarray | None, ...] = ()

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
) -> tuple[np.ndarray | None, ...]:
    corners = [_corners(g.membership) for _, g in entries]
    a, b, c, d = (np.array([[t[i]] for t in corners]) for i in range(4))
    # Edge as np.interp evaluates it: slope (x - a) with slope 1 / (b - a) rising,
    # 1 - (x - c) / (d - c) falling; a step (too narrow an edge) has slope 0.
    rise = np.array(
        [[1.0 / (t[1] - t[0]) if _sloped(t[0], t[1]) else 0.0] for t in corners]
    )
    fall = np.array(
        [[-1.0 / (t[3] - t[2]) if _sloped(t[2], t[3]) else 0.0] for t in corners]
    )
    offset = np.array([[1.0 if _sloped(t[2], t[3]) else 0.0] for t in corners])
    period = None
    if corners[0][4] is not None:
        period = np.array([[t[4]] for t in corners], dtype=float)
    return a, b, c, d, rise, fall, offset, period


def _gaussian_params(
    entries: Sequence[tuple[str, PredicateGrounding]],
) -> tuple[np.ndarray | None, ...]:
    memberships = [g.membership for _, g in entries]
    means = np.array([m.mean for m in memberships], dtype=float)  # (k,) or (k, w)
    sigma = np.array([[m.sigma] for m in memberships], dtype=float)
    return means, 2.0 * sigma * sigma


def plan_evaluation(keys: Sequence[tuple[str, PredicateGrounding]]) -> EvaluationPlan:
    """Group the (predicate, grounding) keys for :func:`evaluate_plan`.

    >>> from anchoring.predicates import Categorical
    >>> plan = plan_evaluation([
    ...     ("small", PredicateGrounding("size", Trapezoid(0, 0, 0.1, 0.2))),
    ...     ("cup", PredicateGrounding("shape", Categorical({"cup": 1.0}))),
    ...     ("large", PredicateGrounding("size", Trapezoid(0.1, 0.2, 1, 2))),
    ... ])
    >>> [(group.family, group.keys.tolist()) for group in plan.groups]
    [('trapezoid', [0, 2]), ('label', [1])]
    """
    members: dict[tuple[object, ...], list[int]] = {}
    for k, (_, g) in enumerate(keys):
        family, agree = _family(g)
        members.setdefault((g.attribute, g.component, family, agree), []).append(k)
    groups = []
    for (_, _, family, _), ks in members.items():
        entries = tuple(keys[k] for k in ks)
        params: tuple[np.ndarray | None, ...] = ()
        if family == "trapezoid":
            params = _trapezoid_params(entries)
        elif family == "gaussian":
            params = _gaussian_params(entries)
        groups.append(KeyGroup(family, np.array(ks, dtype=int), entries, params))
    return EvaluationPlan(len(keys), tuple(groups))


def _trapezoids(x: np.ndarray, params: tuple[np.ndarray | None, ...]) -> np.ndarray:
    """Return the (k, m) degrees of k trapezoids on m values (see :func:`trapezoid`)."""
    a, b, c, d, rise_slope, fall_slope, fall_offset, period = params
    x = x[None, :]
    if period is not None:
        x = a + np.mod(x - a, period)  # circular quantity mapped into [a, a + period)
    rise = np.where(x >= b, 1.0, (x - a) * rise_slope)
    fall = np.where(x <= c, 1.0, (x - c) * fall_slope + fall_offset)
    return np.maximum(np.minimum(rise, fall), 0.0) + 0.0  # + 0.0: no -0.0 degrees


def _gaussians(x: np.ndarray, params: tuple[np.ndarray | None, ...]) -> np.ndarray:
    """Return the (k, m) degrees of k Gaussian prototypes on m values."""
    means, two_sigma2 = params
    assert means is not None and two_sigma2 is not None
    if means.ndim == 1:
        delta = x[None, :] - means[:, None]
        squared = delta * delta
    else:
        delta = x[None, :, :] - means[:, None, :]
        squared = np.sum(delta * delta, axis=-1)
    return np.exp(-squared / two_sigma2)  # μ = exp(-d² / 2σ²)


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
    the possibility) and ``observed`` is False there.

    Raises:
        ValueError: If an attribute has the wrong kind or shape for its predicate
            (naming the first such key).
    """
    n = len(table)
    degrees = np.ones((plan.n_keys, n))
    observed = np.zeros((plan.n_keys, n), dtype=bool)
    for group in plan.groups:
        column = table.column(group.grounding.attribute)
        if column is None:
            continue  # nobody carries the attribute: neutral and unobserved
        _check_kind(group, column)
        keys = group.keys
        observed[keys] = column.observed
        if group.family == "label":
            assert column.levels is not None and column.codes is not None
            per_level = np.array(
                [g.degrees(column.levels) for _, g in group.entries], dtype=float
            )
            values = per_level[:, column.codes]  # once per distinct label
            if not column.everywhere:
                values[:, ~column.observed] = 1.0
            degrees[keys] = values
            continue
        seen = column.values if column.everywhere else column.values[column.observed]
        if group.family == "single":
            values = group.grounding.degrees(seen)[None, :]
        else:
            x = group.grounding.select(seen)  # the shape checks, once per group
            if group.family == "trapezoid":
                values = _trapezoids(x, group.params)
            else:
                values = _gaussians(x, group.params)
        if column.everywhere:
            degrees[keys] = values
        else:
            degrees[np.ix_(keys, column.observed)] = values
    return degrees, observed
