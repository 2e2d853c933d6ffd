"""Factored beliefs: a known part and independent factors of uncertain atoms.

Actions are deterministic and all uncertainty lies in the initial state, so a belief is the set
of states of the initial worlds that agree on every observation so far. A :class:`Belief` never
lists that set: it is a *known* state (the value of every atom outside the factors) and a tuple
of :class:`Factor` s over disjoint sets of atoms, each the set of joint values its atoms take;
the states of the belief are the known part combined with one value of every factor, all
combinations. The initial factors are the constraint-linked groups of hidden atoms
(:mod:`planner.belief.initial`): ctp's 100 edges give 100 factors of two values (2^100 worlds in
200 values), colorballs one factor per ball position and per ball colour.

**Invariant**: every atom of a factor takes both values in it (constant atoms move to the known
part, :meth:`Belief.make`), so a conjunction of literals is known exactly when it mentions no
factor atom and holds in the known part.

**Lazy atoms**: a hidden atom the constraints define as a function of others
(:mod:`planner.belief.derived`) is in no factor. It is uncertain, its value computed in every
state the belief yields; :func:`settle` moves it to the known part once it is constant over the
factors it reads, and :func:`materialize` puts it into a factor (the merge of those it reads)
when a query, an observation or a condition reads it.

What a belief knows is decided in :mod:`planner.belief.queries`; what an action does to it in
:mod:`planner.belief.progression`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

from planner.belief.compiled import atoms_mask, test_of
from planner.belief.derived import Definition, Definitions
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
from planner.grounding.ground import GroundTask

__all__ = [
    "CONSTANT_MEMO",
    "GROUP_LIMIT",
    "Belief",
    "Factor",
    "TooManyWorlds",
    "count_worlds",
    "initial_belief",
    "initial_worlds",
    "iter_worlds",
    "known_true_mask",
    "materialize",
    "sample_worlds",
    "settle",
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
        mask = atoms_mask(formula)
        if mask & self.lazy:
            return materialize(self, mask & self.lazy).restrict(formula)
        touched = [f for f in self.factors if f.mask & mask]
        test = test_of(formula)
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


#: Entries of :attr:`planner.belief.derived.Definitions.constant` kept before it is emptied.
CONSTANT_MEMO = 200_000


def settle(
    known: int,
    factors: Sequence[Factor],
    lazy: int,
    defs: Definitions | None,
    changed: int,
) -> tuple[int, int]:
    """Move the lazy atoms constant over the factors they read into ``known``.

    Only the atoms reading ``changed`` are checked (-1: all); whether a definition is
    constant over given factors is remembered in ``defs.constant``.

    Returns:
        The new known part and lazy mask.
    """
    assert defs is not None
    free = mask_of(factors)
    for d in defs.items:
        bit = 1 << d.atom
        if not lazy & bit or not d.reads & changed:
            continue
        if not d.reads & free:
            value: bool | None = d.value(known)
        else:
            value = _constant(d, known, factors, defs)
        if value is None:
            continue
        lazy &= ~bit
        if value:
            known |= bit
    return known, lazy


def _constant(
    d: Definition, known: int, factors: Sequence[Factor], defs: Definitions
) -> bool | None:
    """Return the value of ``d`` if it is the same in every state, else None.

    ``d`` reads a factor atom, and every factor atom takes both values, so its disjunction
    cannot be false everywhere: it is constant (true) exactly when one literal holds in
    the known part, or when one of the factors it reads makes a literal true in each of
    its values (the factors are independent: otherwise a value falsifying every literal
    could be picked from each).
    """
    outside = d.reads & ~mask_of(factors)
    if known & d.pos & outside or ~known & d.neg & outside:
        return not d.negated
    for f in factors:
        if not f.mask & d.reads:
            continue
        key = (d.atom, f)
        always = defs.constant.get(key)
        if always is None:
            pos, neg = d.pos & f.mask, d.neg & f.mask
            always = all(v & pos or ~v & neg for v in f.values)
            if len(defs.constant) >= CONSTANT_MEMO:
                defs.constant.clear()  # a memo, not a record: bound its memory
            defs.constant[key] = always
        if always:
            return not d.negated
    return None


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


def uncertain_mask(belief: Belief) -> int:
    """Return the bits on which the states of ``belief`` disagree."""
    return belief.free


def known_true_mask(belief: Belief) -> int:
    """Return the bits set in every state of ``belief``."""
    return belief.known
