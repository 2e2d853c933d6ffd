"""A stuck walk: learning what it is stuck on, or going where any sensing informs.

The walk of :mod:`planner.search.conditional` is stuck when the next step of its sample
world's plan (or the goal) is uncertain and no sensing action that applies where it stands
tells about it. :class:`StuckWalk` builds what follows there:

* first it learns the uncertain atoms of the blocking condition: the sensing action that
  tells most about them (:class:`planner.search.telling.Telling`), reached by a way known to
  be safe, is sensed, and in each outcome where they are still uncertain the next one is;
  once they are known, or nothing reachable tells more, the outcome is planned anew. Every
  sensing step splits the belief, so this ends;
* when nothing reachable tells about them, it goes to the nearest position where any
  informative sensing action applies (:meth:`planner.search.sensing.SensingChoice.way_to`),
  or, failing that, where the engine plans one for the sample world.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

from planner import formula as fm
from planner.belief.factored import Belief
from planner.belief.progression import progress, split
from planner.belief.queries import known_applicable
from planner.classical.engines import CallResult, CallStatus, Query
from planner.grounding.ground import GroundAction, GroundTask
from planner.plan import ActionNode, Plan, SenseNode
from planner.search.limits import SearchFailed
from planner.search.sensing import SensingChoice
from planner.search.telling import Sense, Telling


class Search(Protocol):
    """What a stuck walk needs of the conditional search that runs it."""

    task: GroundTask
    senses: SensingChoice

    def solve(self, belief: Belief, depth: int) -> Plan:
        """Return a plan node for ``belief``."""
        ...

    def build(self, steps: list, node: Plan, depth: int) -> Plan:
        """Return the nodes of a walk's ``steps`` ending in ``node``."""
        ...

    def lookup(self, b: Belief) -> tuple[bool, Plan]:
        """Return a node built before that is valid for ``b``, if any."""
        ...

    def remember(self, b: Belief, node: Plan) -> None:
        """Record ``node`` as the plan for ``b``."""
        ...

    def check(self, depth: int) -> None:
        """Raise when the deadline or the depth bound is passed."""
        ...

    def prefetch(self, beliefs: list[Belief]) -> None:
        """Plan, in batched classical calls, for beliefs the search will solve next."""
        ...

    def call(self, queries: list[Query]) -> list[CallResult]:
        """Return the classical engine's answers to ``queries``."""
        ...


class StuckWalk:
    """The plans that follow a stuck walk (see the module docstring).

    Args:
        search: the conditional search.
        telling: where sensing tells about given atoms.
    """

    def __init__(self, search: Search, telling: Telling) -> None:
        self.search = search
        self.telling = telling
        self.senses = search.senses

    def to_sensing_position(
        self, b: Belief, world: int, wanted: int, blocking: fm.Formula, depth: int
    ) -> Plan:
        """Plan a way to where sensing tells about ``blocking`` (stuck on it in ``b``).

        First as :class:`planner.search.telling.Telling` says (what tells most about the
        uncertain atoms of ``blocking``, sensed there, and so on while they stay
        uncertain: :meth:`_learn`); when nothing reachable tells about them, a way to
        any informative sensing position on ``wanted`` atoms, planned for ``world``.
        """
        candidates = [s for s in self.senses.sensing if self.senses.observe_mask[s.index] & wanted]
        if not candidates:
            raise SearchFailed("an uncertain precondition cannot be observed")
        rest = fm.assign(blocking, ~b.free, b.known)
        if rest not in (fm.TRUE, fm.FALSE):
            target = _mask(fm.atoms_of(rest))
            where = self.telling.where(b, target)
            if where is not None:
                return self._learn(b, where, target, depth)
        return self._any_sensing_position(b, world, wanted, depth)

    def _any_sensing_position(
        self, b: Belief, world: int, wanted: int, depth: int
    ) -> Plan:
        """Plan (for ``world``) a way to where any sensing action on ``wanted`` informs."""
        candidates = [s for s in self.senses.sensing if self.senses.observe_mask[s.index] & wanted]
        way = self.senses.way_to(b, wanted)  # safe in the belief, found in-process
        if way is not None:
            return self._follow(b, world, way, depth)
        goal = fm.disjoin(s.pre for s in candidates)
        if fm.compile_test(goal)(world):
            raise SearchFailed("sensing applies in the sample world but tells nothing")
        result = self.search.call([Query(world, goal)])[0]
        if result.status is not CallStatus.SOLVED or not result.plan:
            raise SearchFailed(
                f"no way to an informative sensing position ({result.status.value})"
            )
        return self._follow(
            b, world, [self.search.task.actions[i] for i in result.plan], depth
        )

    def _follow(
        self, b: Belief, world: int, way: list[GroundAction], depth: int
    ) -> Plan:
        """Take ``way`` (to a sensing position, for ``world``) in ``b``, then solve on."""
        steps: list[tuple[Belief, GroundAction, dict | None, tuple[bool, ...] | None]] = []
        for action in way:
            if not known_applicable(action, b):
                raise SearchFailed(
                    "the way to a sensing position is not known to be safe"
                )
            if action.is_sensing:
                parts = split(action, b)
                mine = action.observation(world)
                steps.append((b, action, {k: p for k, p in parts.items() if k != mine}, mine))
                b = parts[mine]
            else:
                steps.append((b, action, None, None))
                b = progress(action, b)
            world = action.apply(world)
        return self.search.build(steps, self.search.solve(b, depth + len(steps)), depth)

    def _go(
        self,
        b: Belief,
        way: Sequence[GroundAction],
        depth: int,
        then: Callable[[Belief, int], Plan],
    ) -> Plan:
        """Take ``way`` (ordinary actions) in ``b``; ``then(its end, depth)`` follows."""
        steps: list[tuple[Belief, GroundAction]] = []
        for action in way:
            if not known_applicable(action, b):
                raise SearchFailed(
                    "the way to a sensing position is not known to be safe"
                )
            steps.append((b, action))
            b = progress(action, b)
        node = then(b, depth + len(steps))
        for b_k, action in reversed(steps):
            node = ActionNode(action.label, node)
            self.search.remember(b_k, node)
        return node

    def _learn(self, b: Belief, where: Sense, target: int, depth: int) -> Plan:
        """Go and sense as ``where`` says, then learn on about ``target`` in each outcome.

        Each outcome in which ``target`` is still uncertain goes on with the next sensing
        :class:`planner.search.telling.Telling` finds for it; once it is known, or nothing
        reachable tells more, the outcome is planned anew. Every sensing step splits the
        belief, so this ends.
        """

        def sense(at: Belief, d: int) -> Plan:
            parts = split(where.sensing, at)
            self.search.prefetch([p for p in parts.values() if not target & p.free])
            branches = {
                key: self._learn_more(part, target, d + 1) for key, part in parts.items()
            }
            node = SenseNode(
                where.sensing.label,
                tuple(self.search.task.atom_label(a) for a in where.sensing.observes),
                tuple(sorted(branches.items(), reverse=True)),
            )
            self.search.remember(at, node)
            return node

        return self._go(b, where.way, depth, sense)

    def _learn_more(self, b: Belief, target: int, depth: int) -> Plan:
        """Return a plan for ``b``: learning on about ``target`` while something tells."""
        self.search.check(depth)
        found, node = self.search.lookup(b)
        if found:
            return node
        if target & b.free:
            where = self.telling.where(b, target)
            if where is not None:
                return self._learn(b, where, target, depth)
        return self.search.solve(b, depth)


def _mask(atoms) -> int:  # type: ignore[no-untyped-def]
    m = 0
    for a in atoms:
        m |= 1 << a
    return m
