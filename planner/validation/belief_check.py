"""Execute a conditional plan on a belief: exact for any number of worlds, linear in the plan.

A plan is valid for a belief when every step's precondition is known in the belief that reaches
it, every sensing step can have more than one outcome there (one is enough for a sensing action
with effects, taken for them) and has a branch for each possible one, its outcome read after its
effects, and the goal is known at every leaf. :class:`BeliefChecker` walks the plan with
:class:`planner.belief.factored.Belief` values, never with worlds. Before a node, the belief is
projected onto the atoms that the node's sub-plan reads (preconditions, conditions of effects,
observed atoms, the goal): independent factors nobody reads any more are dropped, so a shared
sub-plan reached with beliefs that differ only in what it never reads is checked once.

A fail leaf (``(:fail)``) is accepted where ``fail_ok`` says so: the search passes the states
it has proven dead; the validator accepts every fail leaf here and decides them world by world
(whether the world has a plan), in all its worlds or a sample.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from planner import formula as fm
from planner.belief.factored import Belief
from planner.belief.progression import progress, split
from planner.belief.queries import known, known_applicable
from planner.grounding.ground import GroundTask
from planner.plan import ActionNode, FailNode, Node, Plan

#: The one failure that may turn into a pass later (the search proves more states dead).
FAIL_LEAF = "a fail leaf where a plan may exist"


@dataclass(frozen=True, slots=True)
class BeliefFailure:
    """Where a plan fails on a belief.

    Attributes:
        step: plan steps executed before the failure (0 = the first step).
        action: the plan action at the failure, or ``None`` at a goal leaf.
        reason: why it failed.
    """

    step: int
    action: str | None
    reason: str


class BeliefChecker:
    """Check plans on beliefs of one task, remembering the (node, belief) pairs that passed.

    Args:
        task: the ground task.
        fail_ok: whether a fail leaf is acceptable for a belief (default: never).
    """

    def __init__(
        self, task: GroundTask, fail_ok: Callable[[Belief], bool] | None = None
    ) -> None:
        self.task = task
        self.fail_ok = fail_ok or (lambda b: False)
        self._goal_reads = _mask(fm.atoms_of(task.goal))
        self._action_reads = [
            _mask(fm.atoms_of(a.pre))
            | _mask(x for cond, _, _ in a.conditional for x in fm.atoms_of(cond))
            | _mask(a.observes)
            for a in task.actions
        ]
        self._reads: dict[Node, int] = {}
        self._passed: set[tuple[Plan, Belief]] = set()
        # (node, projected belief) pairs that failed whatever ``fail_ok`` says, with the
        # failure's step counted from the pair: the search tries the same candidate nodes on
        # the same beliefs again and again (doors15: three checks in four repeat one that
        # failed).
        self._failed: dict[tuple[Plan, Belief], BeliefFailure] = {}

    def reads(self, node: Plan) -> int:
        """Return the atoms that ``node``'s sub-plan reads (its goal leaves included)."""
        if node is None:
            return self._goal_reads
        if isinstance(node, FailNode):
            return 0
        done = self._reads.get(node)
        if done is not None:
            return done
        stack: list[tuple[Node, bool]] = [(node, False)]
        while stack:
            n, expanded = stack.pop()
            if n in self._reads:
                continue
            kids = [n.next] if isinstance(n, ActionNode) else [c for _, c in n.branches]
            pending = [
                k
                for k in kids
                if k is not None
                and not isinstance(k, FailNode)
                and k not in self._reads
            ]
            if pending and not expanded:
                stack.append((n, True))
                stack.extend((k, False) for k in pending)
                continue
            index = self.task.by_label.get(n.action)
            m = self._action_reads[index] if index is not None else 0
            for k in kids:
                m |= (
                    self.reads(k)
                    if k is None or isinstance(k, FailNode)
                    else self._reads[k]
                )
            self._reads[n] = m
        return self._reads[node]

    def check(self, plan: Plan, belief: Belief) -> BeliefFailure | None:
        """Return the first failure of ``plan`` on ``belief``, or ``None`` if it is valid."""
        seen: set[tuple[Plan, Belief]] = set()
        # Every (node, belief) pair entered, with its step and the index of its parent: a
        # failure fails its ancestors too, and is remembered for each of them.
        trail: list[tuple[tuple[Plan, Belief], int, int]] = []
        stack: list[tuple[Plan, Belief, int, int]] = [(plan, belief, 0, -1)]
        while stack:
            node, b, step, parent = stack.pop()
            if isinstance(node, FailNode):
                if not self.fail_ok(b):
                    return BeliefFailure(step, None, FAIL_LEAF)
                continue
            b = b.project(self.reads(node))
            key = (node, b)
            if key in self._passed or key in seen:
                continue
            known_failure = self._failed.get(key)
            if known_failure is not None:
                failure = replace(known_failure, step=step + known_failure.step)
                self._blame(trail, parent, failure)
                return failure
            seen.add(key)
            trail.append((key, step, parent))
            children, failed = self._step(node, b, step)
            if failed is not None:
                self._blame(trail, len(trail) - 1, failed)
                return failed
            me = len(trail) - 1
            stack.extend((child, part, step + 1, me) for child, part in children)
        self._passed |= seen
        return None

    def _blame(
        self,
        trail: list[tuple[tuple[Plan, Belief], int, int]],
        index: int,
        failure: BeliefFailure,
    ) -> None:
        """Remember ``failure`` for the pair at ``index`` and each of its ancestors."""
        while index >= 0:
            key, step, parent = trail[index]
            self._failed[key] = replace(failure, step=failure.step - step)
            index = parent

    def _step(
        self, node: Node | None, b: Belief, step: int
    ) -> tuple[list[tuple[Plan, Belief]], BeliefFailure | None]:
        """Check one node on its (projected) belief.

        Returns:
            The children with the beliefs they are reached with, or the failure.
        """
        if node is None:
            if not known(b, self.task.goal):
                return [], BeliefFailure(step, None, "the goal is not known to hold")
            return [], None
        index = self.task.by_label.get(node.action)
        if index is None:
            return [], BeliefFailure(
                step, node.action, "unknown or never applicable action"
            )
        action = self.task.actions[index]
        if not known_applicable(action, b):
            return [], BeliefFailure(step, node.action, "precondition not known to hold")
        if isinstance(node, ActionNode):
            if action.is_sensing:
                return [], BeliefFailure(
                    step, node.action, "sensing action without branches"
                )
            return [(node.next, progress(action, b))], None
        if node.observes != tuple(self.task.atom_label(a) for a in action.observes):
            return [], BeliefFailure(
                step, node.action, "observes other atoms than the action senses"
            )
        parts = split(action, b)
        if len(parts) < 2 and not action.has_effects:  # taken for its effects, else
            return [], BeliefFailure(step, node.action, "senses an outcome already known")
        children: list[tuple[Plan, Belief]] = []
        for outcome, part in parts.items():
            found, child = node.branch(outcome)
            if not found:
                return [], BeliefFailure(
                    step, node.action, f"no branch for observation {outcome}"
                )
            children.append((child, part))
        return children, None


def _mask(atoms) -> int:  # type: ignore[no-untyped-def]
    m = 0
    for a in atoms:
        m |= 1 << a
    return m
