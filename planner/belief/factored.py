"""Factored beliefs: a known part and independent factors of uncertain atoms.

Actions are deterministic and all uncertainty lies in the initial state, so a belief is the set
of states of the initial worlds that agree on every observation so far. A :class:`Belief` never
lists that set: it is a *known* state (the value of every atom outside the factors) and a tuple
of :class:`Factor` s over disjoint sets of atoms, each the set of joint values its atoms take;
the states of the belief are the known part combined with one value of every factor, all
combinations. The initial factors are the constraint-linked groups of hidden atoms
(:mod:`planner.belief.initial`): ctp's 100 edges give 100 factors of two values (2^100 worlds in
200 values), colorballs one factor per ball position and per ball colour.

Factors merge only when an action's conditional effect has an uncertain condition (the merged
factor is the joint values of the factors its condition and effects touch), and they shrink
when an effect or an observation makes an atom known, so the size follows the problem's
*width* — how many hidden atoms interact — not its number of worlds. The operations are exact:

* **invariant**: every atom of a factor takes both values in it (constant atoms move to the
  known part), so a conjunction of literals is known exactly when it mentions no factor atom
  and holds in the known part — the common precondition costs two mask tests;
* :func:`known` decides any formula: conjunctions part by part, a disjunction by independent
  groups of disjuncts (a clause fails in some world iff each factor can falsify its part), the
  rest by enumerating the joint values of the factors it touches;
* :func:`progress` applies an action to all states, :func:`split` partitions by an outcome.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

from planner import formula as fm
from planner.belief.derived import Definitions, settle
from planner.belief.factor import Factor, mask_of, merge
from planner.belief.initial import (
    GROUP_LIMIT,
    TooManyWorlds,
    count_worlds,
    initial_worlds,
    iter_worlds,
    sample_worlds,
    world_structure,
)
from planner.formula import Formula
from planner.grounding.ground import GroundAction, GroundTask

__all__ = [
    "GROUP_LIMIT",
    "Belief",
    "Factor",
    "TooManyWorlds",
    "count_worlds",
    "initial_belief",
    "initial_worlds",
    "iter_worlds",
    "known",
    "known_applicable",
    "known_true_mask",
    "outcome",
    "progress",
    "sample_worlds",
    "split",
    "uncertain_mask",
]


@dataclass(frozen=True, slots=True)
class Belief:
    """A set of states: ``known`` combined with one value of every factor.

    Build one with :meth:`make` (which restores the invariant) or :func:`initial_belief`.

    Attributes:
        known: the values of the atoms outside every factor (bits inside factors are 0).
        factors: factors over disjoint atom sets, ordered by mask; every atom of a factor
            takes both values in it.
        lazy: defined atoms (:mod:`planner.belief.derived`) not yet in a factor: each is a
            function of the factors' atoms, takes both values, and joins a factor (the
            merge of the factors it reads) only when something asks for it.
        defs: the task's definitions (needed when ``lazy`` is not 0).
        free: the uncertain atoms: the factors' and the lazy ones.
    """

    known: int
    factors: tuple[Factor, ...]
    lazy: int = 0
    defs: Definitions | None = field(default=None, compare=False, repr=False)
    free: int = field(default=0, compare=False, hash=False)
    _hash: int = field(default=0, compare=False, hash=False, repr=False)

    def __post_init__(self) -> None:
        free = 0
        for f in self.factors:
            if f.mask & free:
                raise ValueError("factors overlap")
            free |= f.mask
        if self.lazy & free:
            raise ValueError("a lazy defined atom is in a factor")
        if self.lazy and (self.defs is None or self.lazy & ~self.defs.mask):
            raise ValueError("a lazy atom has no definition")
        free |= self.lazy
        if self.known & free:
            raise ValueError("the known part sets bits of a factor")
        object.__setattr__(self, "free", free)
        # Beliefs key the search's memos and are hashed far more often than built.
        object.__setattr__(self, "_hash", hash((self.known, self.factors, self.lazy)))

    def __hash__(self) -> int:
        """Return the hash of (known, factors), computed once."""
        return self._hash

    @classmethod
    def make(
        cls,
        known: int,
        factors: Iterable[Factor],
        lazy: int = 0,
        defs: Definitions | None = None,
    ) -> Belief:
        """Return the belief with the constant atoms of ``factors`` moved into ``known``.

        A lazy defined atom that is constant over the factors it reads moves there too.
        """
        out: list[Factor] = []
        for f in factors:
            it = iter(f.values)
            both_and = both_or = next(it)
            for v in it:
                both_and &= v
                both_or |= v
            varying = both_and ^ both_or
            known |= both_and & ~varying
            if not varying:
                continue
            if varying == f.mask:
                out.append(f)
            else:
                out.append(Factor(varying, frozenset(v & varying for v in f.values)))
        out.sort(key=lambda f: f.mask)
        known &= ~mask_of(out)
        if lazy:
            known, lazy = settle(known, out, lazy, defs, -1)
        return cls(known, tuple(out), lazy, defs)

    @classmethod
    def rebuilt(
        cls,
        known: int,
        kept: Sequence[Factor],
        changed: Iterable[Factor],
        lazy: int = 0,
        defs: Definitions | None = None,
    ) -> Belief:
        """Return :meth:`make` of ``kept + changed`` where ``kept`` is already normalised.

        Only the lazy atoms that read a changed factor (or an atom made known) can have
        become constant; ``lazy`` must hold no other constant atom.
        """
        changed = list(changed)
        fresh = cls.make(known, changed)
        factors = sorted((*kept, *fresh.factors), key=lambda f: f.mask)
        known = fresh.known & ~mask_of(kept)
        if lazy:
            touched = mask_of(changed)
            known, lazy = settle(known, factors, lazy, defs, touched)
        return cls(known, tuple(factors), lazy, defs)

    def _derive(self, state: int) -> int:
        """Return ``state`` with the lazy atoms set to their values."""
        if not self.lazy:
            return state
        assert self.defs is not None
        return self.defs.complete(state, self.lazy)

    @classmethod
    def of_states(cls, states: Iterable[int]) -> Belief:
        """Return the belief of an explicit set of states (one factor holds them all)."""
        values = frozenset(states)
        if not values:
            raise ValueError("a belief needs at least one state")
        mask = 0
        for v in values:
            mask |= v
        return cls.make(0, [Factor(mask, values)])

    @property
    def count(self) -> int:
        """Return the number of states (an exact integer, however large)."""
        return math.prod(len(f.values) for f in self.factors)

    def __iter__(self) -> Iterator[int]:
        """Yield every state (all combinations: only for small beliefs)."""
        for combo in itertools.product(*(f.ordered() for f in self.factors)):
            yield self._derive(self.known | sum(combo))

    def __contains__(self, state: object) -> bool:
        if not isinstance(state, int):
            return False
        if state & ~self.free != self.known:
            return False
        if not all(state & f.mask in f.values for f in self.factors):
            return False
        return self._derive(state) == state

    def first(self) -> int:
        """Return the state made of every factor's smallest value."""
        return self._derive(self.known | sum(min(f.values) for f in self.factors))

    def last(self) -> int:
        """Return the state made of every factor's largest value."""
        return self._derive(self.known | sum(max(f.values) for f in self.factors))

    def nth(self, index: int) -> int:
        """Return state ``index`` in the mixed-radix order of the factors' sorted values."""
        state = self.known
        for f in reversed(self.factors):
            ordered = f.ordered()
            index, digit = divmod(index, len(ordered))
            state |= ordered[digit]
        return self._derive(state)

    def spread(self, k: int) -> list[int]:
        """Return up to ``k`` distinct states spread evenly over the order of :meth:`nth`."""
        n = self.count
        if n <= k:
            return list(self)
        return list(dict.fromkeys(self.nth(i * n // k) for i in range(k)))

    def matching(self, start: int, reads: int) -> int | None:
        """Return a state of the belief that agrees with ``start`` on ``reads``, if any.

        Factors are independent, so each one picks its smallest agreeing value.
        """
        if reads & self.lazy:
            return materialize(self, reads & self.lazy).matching(start, reads)
        if (self.known ^ start) & reads & ~self.free:
            return None
        state = self.known
        for f in self.factors:
            r = reads & f.mask
            if not r:
                state |= min(f.values)
                continue
            want = start & r
            pick = [v for v in f.values if v & r == want]
            if not pick:
                return None
            state |= min(pick)
        return self._derive(state)

    def project(self, mask: int) -> Belief:
        """Return the belief over the atoms of ``mask`` only (the others read as false).

        Factors are independent, so what a plan that reads only ``mask`` does is the same
        on the projection as on the belief; projections make beliefs that differ only in
        atoms nobody reads any more equal (ctp: which of two crossed edges was open).
        A lazy defined atom kept keeps the atoms it reads.
        """
        lazy = self.lazy & mask
        if lazy:
            assert self.defs is not None
            for d in self.defs.items:
                if lazy >> d.atom & 1:
                    mask |= d.reads
        if not self.free & ~mask and not self.known & ~mask:
            return self
        kept = [
            f
            if not f.mask & ~mask
            else Factor(f.mask & mask, frozenset(v & mask for v in f.values))
            for f in self.factors
            if f.mask & mask
        ]
        return Belief.make(self.known & mask, kept, lazy, self.defs)

    def restrict(self, formula: Formula) -> Belief | None:
        """Return the states of the belief that satisfy ``formula`` (``None`` if none)."""
        mask = _atoms_mask(formula)
        if mask & self.lazy:
            return materialize(self, mask & self.lazy).restrict(formula)
        touched = [f for f in self.factors if f.mask & mask]
        test = _test(formula)
        if not touched:
            return self if test(self.known) else None
        merged = merge(touched)
        values = frozenset(v for v in merged.values if test(self.known | v))
        if not values:
            return None
        rest = [f for f in self.factors if not f.mask & mask]
        return Belief.rebuilt(
            self.known, rest, [Factor(merged.mask, values)], self.lazy, self.defs
        )


def materialize(belief: Belief, atoms: int) -> Belief:
    """Return ``belief`` with the lazy atoms of ``atoms`` put into factors.

    Each joins the merge of the factors it reads, its value computed in every joint
    value: the same states, now with the atom in a factor.
    """
    atoms &= belief.lazy
    if not atoms:
        return belief
    defs = belief.defs
    assert defs is not None
    factors = list(belief.factors)
    for d in defs.items:
        bit = 1 << d.atom
        if not atoms & bit:
            continue
        touched = [f for f in factors if f.mask & d.reads]
        merged = merge(touched)
        values = frozenset(
            v | bit if d.value(belief.known | v) else v for v in merged.values
        )
        factors = [f for f in factors if not f.mask & d.reads]
        factors.append(Factor(merged.mask | bit, values))
    factors.sort(key=lambda f: f.mask)
    return Belief(belief.known, tuple(factors), belief.lazy & ~atoms, defs)


_ATOMS: dict[Formula, int] = {}
_TESTS: dict[Formula, fm.Test] = {}
_LITERALS: dict[Formula, tuple[int, int] | None] = {}


def _atoms_mask(f: Formula) -> int:
    m = _ATOMS.get(f)
    if m is None:
        m = 0
        for a in fm.atoms_of(f):
            m |= 1 << a
        _ATOMS[f] = m
    return m


def _test(f: Formula) -> fm.Test:
    t = _TESTS.get(f)
    if t is None:
        t = _TESTS[f] = fm.compile_test(f)
    return t


def _literals(f: Formula) -> tuple[int, int] | None:
    if f not in _LITERALS:
        _LITERALS[f] = fm.literal_masks(f)
    return _LITERALS[f]


def initial_belief(task: GroundTask, limit: int = GROUP_LIMIT) -> Belief:
    """Return the belief of all initial worlds: one factor per group of linked hidden atoms.

    Raises:
        TooManyWorlds: if one group alone has more than ``limit`` assignments.
        ValueError: if the constraints admit no world.
    """
    factors = []
    components, definitions = world_structure(task, limit)
    for masks in components:
        if not masks:
            raise ValueError("the initial constraints admit no world")
        mask = 0
        for m in masks:
            mask |= m
        factors.append(Factor(mask, frozenset(masks)))
    hidden = 0
    for a in task.hidden:
        hidden |= 1 << a
    if not definitions.items:
        return Belief.make(task.init & ~hidden, factors)
    return Belief.make(task.init & ~hidden, factors, definitions.mask, definitions)


def known(belief: Belief, formula: Formula) -> bool:
    """Return whether ``formula`` holds in every state of ``belief`` (exactly)."""
    mask = _atoms_mask(formula)
    if not mask & belief.free:
        return _test(formula)(belief.known)
    literals = _literals(formula)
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
    test = _test(formula)
    base = belief.known
    return all(
        test(base | sum(combo))
        for combo in itertools.product(*(f.values for f in touched))
    )


def _independent(parts: Sequence[Formula], factors: Sequence[Factor]) -> list[list]:
    """Group ``parts`` so that no two groups touch the same factor."""
    groups: list[tuple[int, list[Formula]]] = []  # (factor atoms touched, parts)
    for part in parts:
        m = _atoms_mask(part)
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
    mask = _atoms_mask(formula)
    if mask & belief.lazy:
        belief = materialize(belief, mask)
    touched = [f for f in belief.factors if f.mask & mask]
    total = belief.count
    if not touched:
        return total if _test(formula)(belief.known) else 0
    parts = formula[1] if formula[0] == "and" else (formula,)
    untouched = math.prod(len(f.values) for f in belief.factors if not f.mask & mask)
    count = untouched
    for group in _independent(parts, touched):
        g = fm.conjoin(group)
        g_mask = _atoms_mask(g)
        g_factors = [f for f in touched if f.mask & g_mask]
        test = _test(g)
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


def progress(action: GroundAction, belief: Belief) -> Belief:
    """Apply ``action`` to every state of ``belief``."""
    if belief.lazy:
        reads = 0
        for cond, _, _ in action.conditional:
            reads |= _atoms_mask(cond)
        belief = materialize(belief, reads)
    free = belief.free
    lazy, defs = belief.lazy, belief.defs
    uncertain = [
        (cond, c_add | c_del)
        for cond, c_add, c_del in action.conditional
        if _atoms_mask(cond) & free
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
        reach |= _atoms_mask(cond) | effects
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


def uncertain_mask(belief: Belief) -> int:
    """Return the bits on which the states of ``belief`` disagree."""
    return belief.free


def known_true_mask(belief: Belief) -> int:
    """Return the bits set in every state of ``belief``."""
    return belief.known
