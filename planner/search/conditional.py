"""Offline conditional planning by per-branch replanning over explicit beliefs.

The belief at a plan node is the set of states of the initial worlds that reach it. For a
belief, a classical planner (through unified-planning) plans for one *sample world* in it; the
plan is then walked in the belief:

* an action is added only when its precondition holds in **every** state of the belief (so the
  plan is sound by construction);
* before each action, if an atom that a remaining step's precondition (or the goal) depends on
  is uncertain and an applicable sensing action observes it, that sensing action is added and
  the belief split by its outcomes: the sample world's part goes on with the plan, each other
  part is planned recursively. A sensing action whose outcome is already known never splits,
  so it is never added;
* when a needed precondition is uncertain and nothing applicable can tell, a classical call
  plans a way to a state where an informative sensing action applies;
* with independent goal atoms (:mod:`planner.search.subgoals`), the sample world's plan reaches the
  first goal atom not yet known, and the belief where it becomes known is planned anew.

Plans stay compact: a belief met before gets the node built for it, and a node built for a
belief with the same known non-hidden atoms is reused when simulating it on the new belief
succeeds (knowledge about facts the rest of the plan never uses does not fork the plan). Classical
plans are cached and a cached plan (or any suffix) that reaches the goal from a world's state is
used instead of a new call. Calls are batched level by level (the open outcomes of a walk, then
those of their traced walks) into product problems that plan many worlds per engine call
(:mod:`planner.classical.product`). Where the walks' classical plans come from, cached or
called, is :mod:`planner.search.guides`; this module is the AND/OR recursion and the walk.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from planner import formula as fm
from planner.belief.factored import Belief, known_true_mask, uncertain_mask
from planner.belief.progression import progress, split
from planner.belief.queries import known, known_applicable
from planner.classical.engines import CallResult, ClassicalEngine, Query
from planner.grounding.ground import GroundAction, GroundTask
from planner.plan import FAIL, ActionNode, Plan, SenseNode
from planner.search.guides import Guides
from planner.search.limits import (
    SearchExhausted,
    SearchFailed,
    SearchLimits,
    SearchTimeout,
    Unsolvable,
    UnsolvableProof,
)
from planner.search.sensing import SensingChoice, still_leads
from planner.search.sharing import SharedNodes
from planner.search.stuck import StuckWalk
from planner.search.subgoals import Targets
from planner.search.telling import Telling
from planner.validation.belief_check import BeliefChecker

__all__ = [
    "ConditionalSearch",
    "SearchExhausted",
    "SearchFailed",
    "SearchLimits",
    "SearchTimeout",
    "Unsolvable",
]

_GOAL = object()  # memo marker for "the goal holds here" (plan node None)


class ConditionalSearch:
    """Build a conditional plan for a ground task; see the module docstring.

    Args:
        task: the ground task.
        classical: the classical engine (:class:`planner.classical.in_process.FirstSearch` over
            :class:`planner.classical.calls.ClassicalPlanner` in :func:`planner.solve`).
        limits: time and size bounds.
    """

    def __init__(
        self, task: GroundTask, classical: ClassicalEngine, limits: SearchLimits
    ):
        self.task = task
        self.limits = limits
        self.failed: dict[Belief, str] = {}  # beliefs that failed, not by the path: why
        self.failures = 0
        self.in_progress: set[Belief] = set()
        self.initial: Belief | None = None
        hidden = 0
        for a in task.hidden:
            hidden |= 1 << a
        visible = ~hidden & ((1 << len(task.atoms)) - 1)
        # Independent goal atoms planned one at a time (planner.search.subgoals).
        self.targets = Targets(task, limits.serial)
        self.guides = Guides(task, classical, limits, self.targets, visible, self)
        self.checker = BeliefChecker(task, fail_ok=self.guides.all_dead)
        self.nodes = SharedNodes(task, visible, self.checker, limits.reuse_candidates)
        self.pre_mask = [
            self._mask(fm.atoms_of(a.pre)) | self._cond_mask(a) for a in task.actions
        ]
        self.goal_mask = self._mask(fm.atoms_of(task.goal))
        self.senses = SensingChoice(task)
        self.stuck = StuckWalk(self, Telling(task))

    @staticmethod
    def _mask(atoms) -> int:  # type: ignore[no-untyped-def]
        m = 0
        for a in atoms:
            m |= 1 << a
        return m

    def _cond_mask(self, action: GroundAction) -> int:
        m = 0
        for cond, _, _ in action.conditional:
            m |= self._mask(fm.atoms_of(cond))
        return m

    def run(self, worlds: Belief | Sequence[int]) -> Plan:
        """Return a plan that reaches the goal from every state of ``worlds``.

        Args:
            worlds: the initial belief, or its states listed (one explicit factor).

        Raises:
            Unsolvable: some initial world has no classical plan (proven by a complete
                search; the exception's ``proof`` says which world and which search).
            SearchFailed: the search gave up (incomplete, not a proof).
            SearchTimeout: the deadline passed.
        """
        belief = worlds if isinstance(worlds, Belief) else Belief.of_states(worlds)
        self.initial = belief
        plan = self.solve(belief, 0)
        if plan is FAIL:  # allow_fail, and every initial world is dead
            world = belief.first()
            raise Unsolvable(
                UnsolvableProof.of_world(
                    self.task, world, None, self.guides.dead[world]
                )
            )
        return plan

    # The AND/OR recursion.

    def solve(self, belief: Belief, depth: int) -> Plan:
        """Return a plan node for ``belief`` (``None`` when the goal already holds)."""
        self.check(depth)
        found, node = self.lookup(belief)
        if found:
            return node
        if belief in self.in_progress:
            raise SearchFailed("the plan would loop", loop=True)
        failed = self.failed.get(belief)
        if failed is not None:  # tried before from elsewhere in the tree: fail fast
            raise SearchFailed(failed)
        self.in_progress.add(belief)
        try:
            last: SearchFailed | None = None
            on_path = False
            while True:
                serial = self.targets.of(belief) is not None
                for world, guide in self.guides.of(belief):
                    try:
                        node = self._walk(belief, world, guide, depth)
                    except SearchExhausted:
                        raise
                    except SearchFailed as failure:
                        last = failure
                        on_path = on_path or failure.loop
                        self._failed_walk(failure)
                        continue
                    self.remember(belief, node)
                    return node
                if not serial:
                    break
                self.targets.plan_whole(belief)  # one goal atom at a time failed
            if self.limits.allow_fail and self.guides.all_dead(belief):
                self.remember(belief, FAIL)  # no world here can reach the goal
                return FAIL
            message = str(last or "no classical plan leads anywhere from this belief")
            if on_path:  # the failure depends on the path here, not on the belief alone
                raise SearchFailed(message, loop=True)
            self.failed[belief] = message
            raise SearchFailed(message)
        finally:
            self.in_progress.discard(belief)

    def _failed_walk(self, failure: SearchFailed) -> None:
        self.failures += 1
        if self.failures > self.limits.max_failures:
            raise SearchExhausted(
                f"{self.failures} sample-world plans failed; last: {failure}"
            ) from None

    def _walk(
        self, belief: Belief, world: int, guide: tuple[int, ...], depth: int
    ) -> Plan:
        """Follow ``guide`` (a plan for ``world``) in ``belief``; see the module docstring."""
        steps, end = self.trace(belief, world, guide, depth)
        # The other outcomes are solved after the walk, so that one batch of classical
        # calls plans for all of them, and for what their own walks will need.
        opened = [p for _, _, o, _ in steps if o for p in o.values()]
        if end[0] == "stuck":
            _, b, world, wanted, blocking = end
            tail = self.stuck.to_sensing_position(
                b, world, wanted, blocking, depth + len(steps)
            )
            self.guides.prefetch(opened)
        elif end[0] == "open":  # the walk's goal atom is known: plan the rest anew
            self.guides.prefetch([end[1], *opened])
            tail = self.solve(end[1], depth + len(steps))
        else:
            tail = end[1]
            self.guides.prefetch(opened)
        return self.build(steps, None if tail is _GOAL else tail, depth)  # type: ignore[arg-type]

    def build(self, steps: list, node: Plan, depth: int) -> Plan:
        """Return the nodes of ``steps`` ending in ``node``, the other outcomes solved."""
        # Built from the end, each node remembered before the other outcomes of the steps
        # above it are solved, so those can share it.
        for k in range(len(steps) - 1, -1, -1):
            b_k, action, others, mine = steps[k]
            if others is None:
                node = ActionNode(action.label, node)
            else:
                branches = {
                    key: self.solve(part, depth + k + 1) for key, part in others.items()
                }
                branches[mine] = node
                node = SenseNode(
                    action.label,
                    tuple(self.task.atom_label(a) for a in action.observes),
                    tuple(sorted(branches.items(), reverse=True)),
                )
            self.remember(b_k, node)
        return node

    def trace(
        self, belief: Belief, world: int, guide: tuple[int, ...], depth: int
    ) -> tuple[list, tuple]:
        """Walk ``guide`` in ``belief``, leaving the other outcomes of sensing unsolved.

        ``guide`` reaches the goal, or the belief's target (:class:`Targets`): then the walk
        ends where the target is known.

        Returns:
            The steps ``(belief, action, other outcomes or None, own outcome)`` and how the
            walk ended: ``("node", tail)`` (the goal, or a node built before),
            ``("open", belief)`` (the target is known there, the goal is not) or
            ``("stuck", belief, world, wanted atoms)`` where sensing must be reached first.
        """
        acts = self.task.actions
        target = self.targets.of(belief)
        if target is None:
            end_mask, end_goal = self.goal_mask, self.task.goal
        else:
            end_goal = self.targets.goal(target)
            end_mask = self._mask(fm.atoms_of(end_goal))
        steps: list[
            tuple[Belief, GroundAction, dict | None, tuple[bool, ...] | None]
        ] = []
        suffix = [0] * (len(guide) + 1)
        for i in range(len(guide) - 1, -1, -1):
            suffix[i] = suffix[i + 1] | self.pre_mask[guide[i]]
        i = 0
        b = belief
        while True:
            self.check(depth + len(steps))
            if b is not belief:
                found, node = self.lookup(b)
                if found:
                    return steps, ("node", _GOAL if node is None else node)
            if self._goal_known(b):
                return steps, ("node", _GOAL)
            if target is not None and known_true_mask(b) & end_mask == end_mask:
                return steps, ("open", b)
            unknown = uncertain_mask(b)
            needed = (suffix[i] | end_mask) & unknown
            # The condition holding the plan up (a precondition, or the goal).
            blocking = acts[guide[i]].pre if i < len(guide) else end_goal
            sensing = self.senses.pick(b, world, needed, blocking) if unknown else None
            applicable = False
            if sensing is None:
                applicable = i < len(guide) and known_applicable(acts[guide[i]], b)
                if applicable and needed and self.limits.passing:
                    sensing = self.senses.passing(b, needed, unknown)
            if sensing is None and applicable and acts[guide[i]].is_sensing:
                sensing = acts[guide[i]]  # in the guide for its effects: outcome open
            if sensing is not None:
                parts = split(sensing, b)
                mine = sensing.observation(world)
                others = {key: part for key, part in parts.items() if key != mine}
                steps.append((b, sensing, others, mine))
                b = parts[mine]
                if sensing.has_effects:
                    world = sensing.apply(world)
                    if i < len(guide) and guide[i] == sensing.index:
                        i += 1  # the guide's own next step
                    elif not still_leads(acts, guide[i:], world, end_goal):
                        return steps, (
                            "open",
                            b,
                        )  # its effects change the way: plan anew
                continue
            if applicable:
                action = acts[guide[i]]
                steps.append((b, action, None, None))
                b = progress(action, b)
                world = action.apply(world)
                i += 1
                continue
            # Stuck: the next step (or the goal) is uncertain and no applicable sensing helps.
            # One safe action may make a sensing action informative (stain, then inspect).
            informing = self.senses.informing(b, world, needed, blocking)
            if informing is not None:
                steps.append((b, informing, None, None))
                b = progress(informing, b)
                world = informing.apply(world)
                continue
            return steps, ("stuck", b, world, needed | unknown, blocking)

    def prefetch(self, beliefs: list[Belief]) -> None:
        """Plan, in batched classical calls, for beliefs the search will solve next."""
        self.guides.prefetch(beliefs)

    def call(self, queries: list[Query]) -> list[CallResult]:
        """Return the classical engine's answers to ``queries``, within the time left."""
        return self.guides.call(queries)

    # Nodes built before.

    def lookup(self, b: Belief) -> tuple[bool, Plan]:
        """Return ``(True, node)`` for a node valid for ``b`` (``None``: the goal), if any."""
        if self._goal_known(b):
            return True, None
        return self.nodes.find(b)

    def remember(self, b: Belief, node: Plan) -> None:
        """Record ``node`` (``None``: the goal) as the plan for ``b``."""
        self.nodes.remember(b, node)

    def _goal_known(self, b: Belief) -> bool:
        return known(b, self.task.goal)

    def check(self, depth: int) -> None:
        """Raise when the deadline is passed, or the plan deeper than the bound."""
        if time.monotonic() > self.limits.deadline:
            raise SearchTimeout("time limit reached")
        if depth > self.limits.max_depth:
            raise SearchFailed(
                f"plan deeper than {self.limits.max_depth} steps", loop=True
            )
