"""Where to sense to learn what a stuck walk needs: information-directed sensing.

When the walk of :mod:`planner.search.conditional` is stuck (the next step's precondition is
uncertain and no sensing action that applies where it stands tells about it), it has to learn
some uncertain atoms first (wumpus: is the next cell safe). :meth:`Telling.where` says where to
go and what to sense: every sensing action reachable by a way whose every step is known to
apply is scored by the **mutual information** between its outcome and the joint value of the
target atoms (the worlds of the belief counted as equally likely), times :data:`DISCOUNT` per
step of the way, and the best is taken. An outcome that depends on no factor the target's
atoms are in is independent of them and scores nothing, so it is never computed.

Wumpus is why: the stench next to the last diagonal reads a cell of that diagonal and one of
the diagonal before it, so what it says about the blocking cell depends on that earlier
diagonal, and so on back to the first, whose stench and breeze read one cell each. The
information follows that chain (after the first stench, the earlier diagonal's cells are
correlated with the blocking cell and score; the cells of a diagonal nothing has linked to it
do not), where the nearest position that tells about *any* uncertain atom is usually about a
diagonal the blocking cell does not depend on.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from planner import formula as fm
from planner.belief.factor import Factor
from planner.belief.factored import Belief
from planner.belief.queries import known_applicable
from planner.classical.state_space import key_actions, keyed, written_atoms
from planner.grounding.ground import GroundAction, GroundTask
from planner.search.sensing import WAY_BELIEFS

#: Each step of the way multiplies a sensing action's information by this.
DISCOUNT = 0.95
#: Information (bits) below which an outcome counts as independent of the target.
EPSILON = 1e-9


@dataclass(frozen=True, slots=True)
class Sense:
    """Go ``way`` (ordinary actions known to apply, maybe none), then sense ``sensing``."""

    way: tuple[GroundAction, ...]
    sensing: GroundAction


class Telling:
    """The sensing actions of a task, and where to sense to learn given atoms.

    Args:
        task: the ground task.
        max_beliefs: beliefs one search for a sensing position may visit.
        discount: what one step of the way costs (the score is multiplied by it).
    """

    def __init__(
        self,
        task: GroundTask,
        max_beliefs: int = WAY_BELIEFS,
        discount: float = DISCOUNT,
    ) -> None:
        if not 0 < discount <= 1:
            raise ValueError(f"the discount is in (0, 1], got {discount}")
        self.max_beliefs = max_beliefs
        self.discount = discount
        # Sensing actions that change nothing: what one with effects tells is of the
        # state after them, which this scoring does not follow.
        sensing = [a for a in task.actions if a.is_sensing and not a.has_effects]
        changing = written_atoms(task.actions)
        self._always, self._by_atom = key_actions(
            [a for a in task.actions if not a.is_sensing], changing
        )
        self._sense_always, self._sense_by_atom = key_actions(sensing, changing)
        self._keys = _mask(self._by_atom)
        self._sense_keys = _mask(self._sense_by_atom)
        self._bits = max((len(s.observes) for s in sensing), default=0)
        self._pre_mask = [_atoms(a.pre) for a in task.actions]
        self._pre_literal = [fm.literal_masks(a.pre) is not None for a in task.actions]
        self._writes = [a.add | a.delete for a in task.actions]
        self._parent: dict[int, tuple[int, GroundAction] | None] = {}

    def where(self, b: Belief, target: int) -> Sense | None:
        """Return where to go and what to sense to learn most about ``target`` in ``b``.

        Breadth-first from ``b`` (every step an ordinary action known to apply); each
        sensing action that applies where the way reaches is scored once, where it is
        reached first, by its :func:`information` about ``target`` times ``discount`` per
        step; the search stops when no farther action can score more than the best.

        Args:
            b: the belief.
            target: the atoms to learn (bit mask).

        Returns:
            The best sensing action and the way to it (the nearest, then the first
            found, on ties); None when no reachable sensing action tells about ``target``.
        """
        target = expand(b, target)
        if not target:
            return None
        home = _factors_mask(b, target)
        bound = min(self._bits, entropy_of(b, target))
        scored: set[int] = set()
        best: tuple[float, Belief, GroundAction] | None = None
        for depth, known, s in self._reachable(b):
            weight = self.discount**depth
            if best is not None and best[0] >= weight * bound:
                break  # nothing farther can score more
            if s.index in scored:
                continue
            scored.add(s.index)
            reads = outcome_reads(b, s)  # the way changes no uncertain atom
            if not reads & home:
                continue  # independent of the target
            y = b if known == b.known else Belief(known, b.factors, b.lazy, b.defs)
            gain = information(y, s, target) * weight
            if gain > EPSILON and (best is None or gain > best[0]):
                best = (gain, y, s)
        if best is None:
            return None
        return Sense(self._way_to(best[1]), best[2])

    def _reachable(self, b: Belief) -> Iterator[tuple[int, int, GroundAction]]:
        """Yield (steps, known part, sensing action) for each sensing action reached.

        Breadth-first from ``b``, every step an ordinary action known to apply, nearest
        first. Only actions that write no uncertain atom and have no conditional effect
        are taken: they change the known part alone (wumpus' moves), so the beliefs on
        the way are ``b``'s factors with another known part, and a way is searched over
        those known parts (the actions of each way are in ``self._parent``).
        """
        free = b.free
        parent: dict[int, tuple[int, GroundAction] | None] = {b.known: None}
        self._parent = parent
        layer: list[int] = [b.known]
        depth = 0
        lazy_belief = _LazyBelief(b)
        while layer and len(parent) <= self.max_beliefs:
            for known in layer:
                for s in keyed(
                    known & self._sense_keys, self._sense_always, self._sense_by_atom
                ):
                    if self._applies(s, known, lazy_belief, free):
                        yield depth, known, s
            following: list[int] = []
            for known in layer:
                for action in keyed(known & self._keys, self._always, self._by_atom):
                    if self._writes[action.index] & free or action.conditional:
                        continue  # it would change the factors: not taken here
                    if not self._applies(action, known, lazy_belief, free):
                        continue
                    after = action.apply(known)
                    if after in parent:
                        continue
                    parent[after] = (known, action)
                    following.append(after)
            layer = following
            depth += 1

    def _applies(
        self, action: GroundAction, known: int, start: _LazyBelief, free: int
    ) -> bool:
        """Return whether ``action`` is known to apply with known part ``known``."""
        if not self._pre_mask[action.index] & free:
            return action.test(known)
        if self._pre_literal[action.index]:
            return False  # a literal on an uncertain atom
        return known_applicable(action, start.at(known))

    def _way_to(self, y: Belief) -> tuple[GroundAction, ...]:
        """Return the actions of the way to ``y`` found by the last :meth:`_reachable`."""
        steps: list[GroundAction] = []
        link = self._parent[y.known]
        while link is not None:
            known, action = link
            steps.append(action)
            link = self._parent[known]
        return tuple(steps[::-1])


class _LazyBelief:
    """``b``'s factors with another known part, built when asked for."""

    def __init__(self, b: Belief) -> None:
        self.b = b

    def at(self, known: int) -> Belief:
        b = self.b
        return b if known == b.known else Belief(known, b.factors, b.lazy, b.defs)


def entropy_of(b: Belief, atoms: int) -> float:
    """Return the entropy (bits) of the joint value of ``atoms`` over the worlds of ``b``."""
    atoms = expand(b, atoms)
    total = 0.0
    for f in b.factors:
        if not f.mask & atoms:
            continue
        counts: dict[int, int] = {}
        for v in f.values:
            key = v & atoms
            counts[key] = counts.get(key, 0) + 1
        total += _entropy(counts, len(f.values))
    return total


def expand(b: Belief, atoms: int) -> int:
    """Return the uncertain atoms of ``atoms``, a lazy defined one replaced by what it reads."""
    out = atoms & b.free & ~b.lazy
    lazy = atoms & b.lazy
    if lazy:
        assert b.defs is not None
        by_atom = b.defs.by_atom
        while lazy:
            low = lazy & -lazy
            lazy ^= low
            out |= by_atom[low.bit_length() - 1].reads & b.free
    return out


def outcome_reads(b: Belief, sensing: GroundAction) -> int:
    """Return the uncertain atoms the outcome of ``sensing`` in ``b`` is a function of."""
    observed = 0
    for a in sensing.observes:
        observed |= 1 << a
    return expand(b, observed)


def information(b: Belief, sensing: GroundAction, target: int) -> float:
    """Return the mutual information (bits) of ``sensing``'s outcome and ``target``'s atoms.

    The worlds of ``b`` count as equally likely. Only the factors the outcome reads
    matter (the rest of the target is independent of it); each is projected onto the
    atoms read or targeted, and the outcome is computed on the joint projections, so
    no belief is split.

    >>> from planner.belief.factor import Factor
    >>> from planner.grounding.ground import GroundAction
    >>> look = GroundAction("look", (), ("T",), 0, 0, (), (0,), 0)
    >>> b = Belief.make(0, [Factor(0b11, frozenset({0b00, 0b11}))])
    >>> information(b, look, 0b10)  # atom 1 always equals atom 0: one bit
    1.0
    """
    reads = outcome_reads(b, sensing)
    target = expand(b, target)
    factors = [f for f in b.factors if f.mask & reads]
    if not any(f.mask & target for f in factors):
        return 0.0
    keep = reads | target
    projections = [_projection(f, keep) for f in factors]
    lazy = [
        b.defs.by_atom[a]
        for a in sensing.observes
        if b.lazy >> a & 1 and b.defs is not None
    ]
    direct = [a for a in sensing.observes if not b.lazy >> a & 1]
    joint: dict[tuple[tuple[bool, ...], int], int] = {}
    for combo in itertools.product(*projections):
        state = b.known
        weight = 1
        for value, count in combo:
            state |= value
            weight *= count
        seen = tuple(bool(state >> a & 1) for a in direct) + tuple(
            d.value(state) for d in lazy
        )
        key = (seen, state & target)
        joint[key] = joint.get(key, 0) + weight
    by_outcome: dict[tuple[bool, ...], int] = {}
    by_target: dict[int, int] = {}
    for (seen, value), n in joint.items():
        by_outcome[seen] = by_outcome.get(seen, 0) + n
        by_target[value] = by_target.get(value, 0) + n
    total = sum(joint.values())
    gain = _entropy(by_outcome, total) + _entropy(by_target, total)
    return max(0.0, gain - _entropy(joint, total))


#: Factor projections :func:`information` keeps before the memo is emptied.
PROJECTIONS = 100_000
_PROJECTED: dict[tuple[Factor, int], list[tuple[int, int]]] = {}


def _projection(f: Factor, keep: int) -> list[tuple[int, int]]:
    """Return the values of ``f`` restricted to ``keep``, each with how many values give it."""
    key = (f, keep & f.mask)
    found = _PROJECTED.get(key)
    if found is None:
        counts: dict[int, int] = {}
        for v in f.values:
            k = v & keep
            counts[k] = counts.get(k, 0) + 1
        found = list(counts.items())
        if len(_PROJECTED) >= PROJECTIONS:
            _PROJECTED.clear()  # a memo: bound its memory
        _PROJECTED[key] = found
    return found


def _entropy(counts: dict, total: int) -> float:
    return -sum(n / total * math.log2(n / total) for n in counts.values() if n)


def _atoms(f: fm.Formula) -> int:
    return _mask(fm.atoms_of(f))


def _mask(atoms: Iterable[int]) -> int:
    m = 0
    for a in atoms:
        m |= 1 << a
    return m


def _factors_mask(b: Belief, atoms: int) -> int:
    """Return the atoms of the factors that hold some of ``atoms``."""
    m = 0
    for f in b.factors:
        if f.mask & atoms:
            m |= f.mask
    return m
