"""Plan nodes shared between beliefs: found again for the same belief, reused for another.

A belief met before gets the node already built for it. A node built for a belief with the
same known and uncertain *visible* atoms (not hidden ones: the robot's cell, what it holds)
is reused for another when it is valid there, checked exactly on the belief
(:class:`planner.validation.belief_check.BeliefChecker`): that is what keeps the ctp plans
linear (after crossing an edge, which of the two parallel edges was open does not fork the
rest) and the wumpus plans from growing with every diagonal learnt. The last
``reuse_candidates`` nodes of the key are tried, most recent first; one whose first steps
fail on the belief's known part alone is rejected before the exact check.
"""

from __future__ import annotations

from planner import formula as fm
from planner.belief.factored import Belief
from planner.grounding.ground import GroundTask
from planner.plan import ActionNode, Plan, SenseNode
from planner.validation.belief_check import FAIL_LEAF, BeliefChecker

_GOAL = object()  # memo marker for "the goal holds here" (plan node None)


class SharedNodes:
    """The nodes built so far, by belief and by visible knowledge.

    Args:
        task: the ground task.
        visible: the atoms that are not hidden (bit mask).
        checker: the exact check on beliefs.
        reuse_candidates: nodes with the same visible knowledge tried for reuse.
    """

    def __init__(
        self,
        task: GroundTask,
        visible: int,
        checker: BeliefChecker,
        reuse_candidates: int,
    ) -> None:
        self.task = task
        self.visible = visible
        self.checker = checker
        self.reuse_candidates = reuse_candidates
        self.memo: dict[Belief, object] = {}
        self.by_key: dict[tuple[int, int], list[object]] = {}
        self.not_working: set[tuple[Plan, Belief]] = set()  # reuse tried, and failed
        self._literal_pre = [fm.literal_masks(a.pre) for a in task.actions]
        self._observed: dict[int, int] = {}
        for a in task.actions:
            if a.is_sensing and not a.has_effects:
                m = 0
                for atom in a.observes:
                    m |= 1 << atom
                self._observed[a.index] = m

    def key(self, b: Belief) -> tuple[int, int]:
        """Return the visible known true and uncertain atoms of ``b``."""
        return b.known & self.visible, b.free & self.visible

    def find(self, b: Belief) -> tuple[bool, Plan]:
        """Return ``(True, node)`` for a node valid for ``b`` (``None``: the goal), if any."""
        hit = self.memo.get(b)
        if hit is not None:
            return True, None if hit is _GOAL else hit  # type: ignore[return-value]
        tried: set[int] = set()
        for candidate in reversed(self.by_key.get(self.key(b), [])[-self.reuse_candidates :]):
            if id(candidate) in tried:
                continue
            tried.add(id(candidate))
            node = None if candidate is _GOAL else candidate
            if self.works(node, b):  # type: ignore[arg-type]
                self.memo[b] = candidate
                return True, node  # type: ignore[return-value]
        return False, None

    def remember(self, b: Belief, node: Plan) -> None:
        """Record ``node`` (``None``: the goal) as the plan for ``b``."""
        value = _GOAL if node is None else node
        self.memo[b] = value
        self.by_key.setdefault(self.key(b), []).append(value)

    def works(self, node: Plan, b: Belief) -> bool:
        """Return whether ``node`` reaches the goal from every state of ``b``, soundly."""
        if (node, b) in self.not_working:
            return False
        if self.fails_early(node, b):
            return False
        failure = self.checker.check(node, b)
        if failure is not None and failure.reason != FAIL_LEAF:
            self.not_working.add((node, b))  # it fails whatever becomes known dead later
        return failure is None

    def fails_early(self, node: Plan, b: Belief) -> bool:
        """Return True when ``node`` surely fails on ``b`` by its first steps (a quick test).

        The ordinary actions before its first sensing step are followed on the known part
        while each writes no uncertain atom and has no conditional effect: one whose
        precondition (a conjunction of literals) is not known fails the plan, and so does
        a first sensing step without effects whose observed atoms are all known. Anything
        else: False (the checker decides).
        """
        known = b.known
        free = b.free
        while isinstance(node, ActionNode):
            index = self.task.by_label.get(node.action)
            if index is None:
                return False
            action = self.task.actions[index]
            masks = self._literal_pre[index]
            if masks is None or action.conditional or (action.add | action.delete) & free:
                return False
            pos, neg = masks
            if pos & ~known or neg & (known | free):
                return True
            known = action.apply(known)
            node = node.next
        if isinstance(node, SenseNode):
            index = self.task.by_label.get(node.action)
            observed = None if index is None else self._observed.get(index)
            return observed is not None and not observed & free
        return False
