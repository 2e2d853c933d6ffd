"""Execute a conditional plan on a belief: exact for any number of worlds, linear in the plan.

A plan is valid for a belief when every step's precondition is known in the belief that
reaches it, every sensing step can have more than one outcome there and has a branch for each
possible one, and the goal is known at every leaf. :class:`BeliefChecker` walks the plan with
:class:`planner.belief.Belief` values, never with worlds. Before a node, the belief is
projected onto the atoms that the node's sub-plan reads (preconditions, conditions of effects,
observed atoms, the goal): independent factors nobody reads any more are dropped, so a shared
sub-plan reached with beliefs that differ only in what it never reads is checked once.

A fail leaf (``(:fail)``) is accepted where ``fail_ok`` says so: the search passes the states
it has proven dead; the validator accepts every fail leaf here and decides them world by world
(whether the world has a plan), in all its worlds or a sample.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from planner import formula as fm
from planner.belief import Belief, known, known_applicable, progress, split
from planner.grounding import GroundTask
from planner.plan import ActionNode, FailNode, Node, Plan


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
        acts = self.task.actions
        seen: set[tuple[Plan, Belief]] = set()
        stack: list[tuple[Plan, Belief, int]] = [(plan, belief, 0)]
        while stack:
            node, b, step = stack.pop()
            if isinstance(node, FailNode):
                if not self.fail_ok(b):
                    return BeliefFailure(
                        step, None, "a fail leaf where a plan may exist"
                    )
                continue
            b = b.project(self.reads(node))
            key = (node, b)
            if key in self._passed or key in seen:
                continue
            seen.add(key)
            if node is None:
                if not known(b, self.task.goal):
                    return BeliefFailure(step, None, "the goal is not known to hold")
                continue
            index = self.task.by_label.get(node.action)
            if index is None:
                return BeliefFailure(
                    step, node.action, "unknown or never applicable action"
                )
            action = acts[index]
            if not known_applicable(action, b):
                return BeliefFailure(
                    step, node.action, "precondition not known to hold"
                )
            if isinstance(node, ActionNode):
                if action.is_sensing:
                    return BeliefFailure(
                        step, node.action, "sensing action without branches"
                    )
                stack.append((node.next, progress(action, b), step + 1))
                continue
            if node.observes != tuple(self.task.atom_label(a) for a in action.observes):
                return BeliefFailure(
                    step, node.action, "observes other atoms than the action senses"
                )
            parts = split(action, b)
            if len(parts) < 2:
                return BeliefFailure(
                    step, node.action, "senses an outcome already known"
                )
            for outcome, part in parts.items():
                found, child = node.branch(outcome)
                if not found:
                    return BeliefFailure(
                        step, node.action, f"no branch for observation {outcome}"
                    )
                stack.append((child, part, step + 1))
        self._passed |= seen
        return None


def _mask(atoms) -> int:  # type: ignore[no-untyped-def]
    m = 0
    for a in atoms:
        m |= 1 << a
    return m
