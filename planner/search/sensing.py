"""Which sensing action to add where: the choices of the conditional search's walk.

All of them are asked of a :class:`planner.belief.factored.Belief`: is a sensing action
applicable and informative here (does it split the belief), does one of its outcomes settle an
atom the plan needs, which one shrinks the worlds where the blocking condition fails, and which
one safe step makes a sensing action informative.
"""

from __future__ import annotations

from collections.abc import Sequence

from planner import formula as fm
from planner.belief.factored import Belief, known_true_mask, uncertain_mask
from planner.belief.progression import progress, split
from planner.belief.queries import known_applicable, satisfying
from planner.classical.state_space import key_actions, keyed, written_atoms
from planner.grounding.ground import GroundAction, GroundTask

#: Beliefs :meth:`SensingChoice.way_to` may visit before it gives up.
WAY_BELIEFS = 2000


class SensingChoice:
    """The sensing actions of a task, indexed by the atoms they observe.

    Args:
        task: the ground task.
    """

    def __init__(self, task: GroundTask) -> None:
        self.task = task
        self.sensing = [a for a in task.actions if a.is_sensing]
        self.observe_mask = {a.index: _mask(a.observes) for a in self.sensing}
        self.observers: dict[int, list[GroundAction]] = {}
        for sensing in self.sensing:
            for atom in sensing.observes:
                self.observers.setdefault(atom, []).append(sensing)
        self.observed_any = _mask(self.observers)
        self.sense_masks = {a.index: fm.literal_masks(a.pre) for a in self.sensing}
        changing = written_atoms(task.actions)
        self._always, self._by_atom = key_actions(
            [a for a in task.actions if not a.is_sensing], changing
        )
        self._sense_always, self._sense_by_atom = key_actions(self.sensing, changing)

    def way_to(
        self, b: Belief, wanted: int, max_beliefs: int = WAY_BELIEFS
    ) -> list[GroundAction] | None:
        """Return a shortest way, safe in ``b``, to where sensing a ``wanted`` atom informs.

        Breadth-first over beliefs: every step is an ordinary action known to apply in the
        belief it is taken in, and after the last one a sensing action that observes a
        ``wanted`` atom applies and splits the belief (wumpus: moves through cells known
        to be safe only, to a cell where a stench or a breeze tells something). Later
        actions are tried first, as in :mod:`planner.classical.in_process`.

        Returns:
            The actions (at least one), or None when no such way exists among the first
            ``max_beliefs`` beliefs reached.
        """
        targets = [s for s in self.sensing if self.observe_mask[s.index] & wanted]
        if not targets:
            return None
        parent: dict[Belief, tuple[Belief, GroundAction] | None] = {b: None}
        layer = [b]
        while layer and len(parent) <= max_beliefs:
            following: list[Belief] = []
            for x in layer:
                for action in _keyed(known_true_mask(x), self._always, self._by_atom):
                    if not known_applicable(action, x):
                        continue
                    y = progress(action, x)
                    if y in parent:
                        continue
                    parent[y] = (x, action)
                    if any(
                        known_applicable(s, y) and len(split(s, y)) > 1 for s in targets
                    ):
                        return _way(parent, y)
                    following.append(y)
            layer = following
        return None

    def passing(self, b: Belief, needed: int, unknown: int) -> GroundAction | None:
        """Return an applicable sensing action that settles a needed atom in some outcome.

        The plan does not wait for it, but sensing on the way pays: a ball seen (or not) in a
        cell the robot passes rules that cell in or out for the rest of the search, so one
        classical plan serves as many levels of the AND/OR tree as the cells it passes.
        Only atoms correlated with what the remaining plan needs qualify (the ball is in one
        cell only), so facts independent of the plan never fork it.
        """
        known = known_true_mask(b)
        never = ~(known | unknown)
        for s in _keyed(known, self._sense_always, self._sense_by_atom, False):
            if not self.observe_mask[s.index] & unknown:
                continue
            masks = self.sense_masks[s.index]
            if masks is not None:
                pos, neg = masks
                if pos & ~known or neg & ~never:
                    continue
            elif not known_applicable(s, b):
                continue
            parts = split(s, b)
            if len(parts) > 1 and any(
                uncertain_mask(p) & needed != needed for p in parts.values()
            ):
                return s
        return None

    def informing(
        self, b: Belief, world: int, needed: int, blocking: fm.Formula
    ) -> GroundAction | None:
        """Return a known-applicable action after which some sensing action is informative.

        A one-step look-ahead in belief space, for domains where an action's conditional
        effects copy a hidden fact into an observable one before it can be sensed.
        """
        for action in self.task.actions:
            if (
                action.is_sensing
                or not action.conditional
                or not known_applicable(action, b)
            ):
                continue
            after = progress(action, b)
            if uncertain_mask(after) & ~uncertain_mask(b) == 0:
                continue  # makes nothing new uncertain, so nothing new to observe
            if self.pick(after, action.apply(world), needed, blocking) is not None:
                return action
        return None

    def observing(self, atoms: int) -> list[GroundAction]:
        """Return the sensing actions that observe some of ``atoms``, in task order."""
        found: dict[int, GroundAction] = {}
        atoms &= self.observed_any
        while atoms:
            low = atoms & -atoms
            for s in self.observers.get(low.bit_length() - 1, ()):
                found[s.index] = s
            atoms ^= low
        return [found[i] for i in sorted(found)]

    def pick(
        self, b: Belief, world: int, needed: int, blocking: fm.Formula
    ) -> GroundAction | None:
        """Choose an applicable, informative sensing action (directly relevant ones first)."""
        direct = self.observing(needed)
        for s in direct:
            if known_applicable(s, b) and len(split(s, b)) > 1:
                return s
        if not needed:
            return None
        bad = b.count - satisfying(b, blocking)
        if bad == 0:
            return None
        for s in self.sensing:
            if s in direct or not known_applicable(s, b):
                continue
            parts = split(s, b)
            if len(parts) < 2:
                continue
            mine = parts[s.observation(world)]
            if mine.count - satisfying(mine, blocking) < bad:
                return s
        return None


def _keyed(
    true: int,
    always: list[GroundAction],
    by_atom: dict[int, list[GroundAction]],
    later_first: bool = True,
) -> list[GroundAction]:
    """Return the actions keyed on an atom of ``true`` and the unkeyed ones, by index.

    Only these can be known to apply where the atoms of ``true`` are the known true ones
    (see :func:`planner.classical.state_space.key_actions`).
    """
    found = keyed(true, always, by_atom)
    found.sort(key=lambda a: a.index, reverse=later_first)
    return found


def _way(
    parent: dict[Belief, tuple[Belief, GroundAction] | None], b: Belief
) -> list[GroundAction]:
    steps: list[GroundAction] = []
    link = parent[b]
    while link is not None:
        b, action = link
        steps.append(action)
        link = parent[b]
    return steps[::-1]


def _mask(atoms) -> int:  # type: ignore[no-untyped-def]
    m = 0
    for a in atoms:
        m |= 1 << a
    return m


def still_leads(
    actions: Sequence[GroundAction], rest: Sequence[int], state: int, goal: fm.Formula
) -> bool:
    """Return whether the plan ``rest`` still applies from ``state`` and ends in ``goal``.

    The walk asks it of the sample world after a sensing action with effects that the plan
    did not have: its effects may have changed the way.
    """
    for index in rest:
        action = actions[index]
        if not action.test(state):
            return False
        state = action.apply(state)
    return fm.evaluate(goal, state)
