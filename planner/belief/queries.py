"""What a factored belief knows: formulas decided exactly, states counted.

:func:`known` decides any formula on a :class:`~planner.belief.factored.Belief`:

* a formula that touches no factor is tested on the known part, and a conjunction of
  literals that touches one is not known (every factor atom takes both values): the common
  precondition costs two mask tests;
* conjunctions are decided part by part, a disjunction by independent groups of disjuncts (a
  clause fails in some world iff each factor can falsify its part);
* the rest by enumerating the joint values of the factors it touches.

:func:`satisfying` counts the states that satisfy a formula the same way, independent parts
apart. A lazy atom a formula reads is put into a factor first
(:func:`~planner.belief.factored.materialize`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

from planner import formula as fm
from planner.belief.compiled import atoms_mask, literals_of, test_of
from planner.belief.factor import Factor, mask_of
from planner.belief.factored import Belief, materialize
from planner.formula import Formula
from planner.grounding.ground import GroundAction


def known(belief: Belief, formula: Formula) -> bool:
    """Return whether ``formula`` holds in every state of ``belief`` (exactly)."""
    mask = atoms_mask(formula)
    if not mask & belief.free:
        return test_of(formula)(belief.known)
    literals = literals_of(formula)
    if literals is not None:
        return False  # a literal on a factor atom: that atom takes both values
    if mask & belief.lazy:
        belief = materialize(belief, mask)
    tag = formula[0]
    if tag == "and":
        return all(known(belief, part) for part in formula[1])
    touched = [f for f in belief.factors if f.mask & mask]
    if tag == "or" and len(touched) > 1:
        groups = _independent(formula[1], touched)
        if len(groups) > 1:
            return any(known(belief, fm.disjoin(g)) for g in groups)
    test = test_of(formula)
    base = belief.known
    return all(
        test(base | sum(combo))
        for combo in itertools.product(*(f.values for f in touched))
    )


def _independent(parts: Sequence[Formula], factors: Sequence[Factor]) -> list[list]:
    """Group ``parts`` so that no two groups touch the same factor."""
    groups: list[tuple[int, list[Formula]]] = []  # (factor atoms touched, parts)
    for part in parts:
        m = atoms_mask(part)
        reach = mask_of(f for f in factors if f.mask & m)
        joined = [part]
        keep = []
        for g_mask, g_parts in groups:
            if reach and g_mask & reach:
                reach |= g_mask
                joined = g_parts + joined
            else:
                keep.append((g_mask, g_parts))
        keep.append((reach, joined))
        groups = keep
    return [g for _, g in groups]


def satisfying(belief: Belief, formula: Formula) -> int:
    """Return how many states of ``belief`` satisfy ``formula`` (independent parts apart)."""
    mask = atoms_mask(formula)
    if mask & belief.lazy:
        belief = materialize(belief, mask)
    touched = [f for f in belief.factors if f.mask & mask]
    total = belief.count
    if not touched:
        return total if test_of(formula)(belief.known) else 0
    parts = formula[1] if formula[0] == "and" else (formula,)
    untouched = math.prod(len(f.values) for f in belief.factors if not f.mask & mask)
    count = untouched
    for group in _independent(parts, touched):
        g = fm.conjoin(group)
        g_mask = atoms_mask(g)
        g_factors = [f for f in touched if f.mask & g_mask]
        test = test_of(g)
        count *= sum(
            1
            for combo in itertools.product(*(f.values for f in g_factors))
            if test(belief.known | sum(combo))
        )
        if not count:
            return 0
    return count


def known_applicable(action: GroundAction, belief: Belief) -> bool:
    """Return whether ``action``'s precondition holds in every state of ``belief``."""
    return known(belief, action.pre)
