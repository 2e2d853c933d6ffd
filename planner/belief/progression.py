"""What an action does to a factored belief: its effects, then what it observes.

:func:`progress` applies an action to every state of a
:class:`~planner.belief.factored.Belief`. Effects whose condition is known change the known
part and cut the atoms they write out of the factors; a conditional effect whose condition is
uncertain merges the factors its condition and effects touch into their joint values (the only
place factors merge: localize's ``checking``), so a belief's size follows the problem's *width*,
how many hidden atoms interact, not its number of worlds. :func:`split` partitions a belief by
a sensing action's outcome, factor by factor: the outcomes are the combinations of each touched
factor's own partition.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

from planner.belief.compiled import atoms_mask
from planner.belief.factor import Factor, mask_of
from planner.belief.factored import Belief, materialize
from planner.formula import Formula
from planner.grounding.ground import GroundAction


def progress(action: GroundAction, belief: Belief) -> Belief:
    """Apply ``action`` to every state of ``belief``."""
    if belief.lazy:
        reads = 0
        for cond, _, _ in action.conditional:
            reads |= atoms_mask(cond)
        belief = materialize(belief, reads)
    free = belief.free
    lazy, defs = belief.lazy, belief.defs
    uncertain = [
        (cond, c_add | c_del)
        for cond, c_add, c_del in action.conditional
        if atoms_mask(cond) & free
    ]
    if not uncertain:
        after = action.apply(belief.known)
        written = action.add | action.delete
        for test, (_, c_add, c_del) in zip(
            action.cond_tests, action.conditional, strict=True
        ):
            if test(belief.known):
                written |= c_add | c_del
        if not written & free:
            return Belief(after, belief.factors, lazy, defs)
        kept = [f for f in belief.factors if not f.mask & written]
        cut = [
            Factor(f.mask & ~written, frozenset(v & ~written for v in f.values))
            for f in belief.factors
            if f.mask & written and f.mask & ~written
        ]
        return Belief.rebuilt(
            after & ~mask_of(kept) & ~mask_of(cut), kept, cut, lazy, defs
        )
    reach = 0
    for cond, effects in uncertain:
        reach |= atoms_mask(cond) | effects
    touched = [f for f in belief.factors if f.mask & reach]
    rest = [f for f in belief.factors if not f.mask & reach]
    mask = mask_of(touched) | (reach & ~free) & _effect_atoms(uncertain)
    values = frozenset(
        action.apply(belief.known | sum(combo)) & mask
        for combo in itertools.product(*(f.values for f in touched))
    )
    # The other atoms change the same way in every state: take them from one.
    probe = action.apply(belief.known | sum(min(f.values) for f in touched))
    written = action.add | action.delete
    for test, (_, c_add, c_del) in zip(
        action.cond_tests, action.conditional, strict=True
    ):
        if test(belief.known):
            written |= c_add | c_del
    written &= ~mask
    kept = [f for f in rest if not f.mask & written]
    cut = [
        Factor(f.mask & ~written, frozenset(v & ~written for v in f.values))
        for f in rest
        if f.mask & written and f.mask & ~written
    ]
    known_part = probe & ~mask & ~mask_of(kept) & ~mask_of(cut)
    return Belief.rebuilt(known_part, kept, [*cut, Factor(mask, values)], lazy, defs)


def _effect_atoms(uncertain: Sequence[tuple[Formula, int]]) -> int:
    m = 0
    for _, effects in uncertain:
        m |= effects
    return m


def outcome(action: GroundAction, state: int) -> tuple[bool, ...]:
    """Return the values of the atoms ``action`` observes in ``state`` (read, not applied)."""
    return tuple(bool(state >> a & 1) for a in action.observes)


def split(action: GroundAction, belief: Belief) -> dict[tuple[bool, ...], Belief]:
    """Return the beliefs after sensing ``action`` in ``belief``, by outcome (high first).

    The action's effects apply first (:func:`progress`); the outcome is what it observes in
    the states after them. Factors are independent, so the outcomes are the combinations
    of each touched factor's own partition by the observed atoms it holds.
    """
    if action.has_effects:
        belief = progress(action, belief)
    observed = 0
    for a in action.observes:
        observed |= 1 << a
    if observed & belief.lazy:
        belief = materialize(belief, observed)
    touched = [f for f in belief.factors if f.mask & observed]
    if not touched:
        return {outcome(action, belief.known): belief}
    rest = [f for f in belief.factors if not f.mask & observed]
    partitions = []
    for f in touched:
        parts: dict[int, set[int]] = {}
        r = f.mask & observed
        for v in f.values:
            parts.setdefault(v & r, set()).add(v)
        partitions.append(
            [
                (seen, Factor(f.mask, frozenset(vs)))
                for seen, vs in sorted(parts.items())
            ]
        )
    out: dict[tuple[bool, ...], Belief] = {}
    for combo in itertools.product(*partitions):
        seen = belief.known | sum(s for s, _ in combo)
        out[outcome(action, seen)] = Belief.rebuilt(
            belief.known, rest, [f for _, f in combo], belief.lazy, belief.defs
        )
    return dict(sorted(out.items(), reverse=True))
