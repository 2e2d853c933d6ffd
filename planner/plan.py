"""Conditional plans: trees (DAGs where knowledge states recur) of actions and sensing branches.

A plan is a node, ``None`` or :data:`FAIL`; ``None`` marks the place where the goal holds,
:data:`FAIL` (the seed paper's ``(:fail)``) a place where the plan gives up because the worlds
that reach it admit no plan (``solve(..., allow_fail=True)``). An :class:`ActionNode` runs one
action and continues; a :class:`SenseNode` runs a sensing action and continues on the branch
labelled by the observed values. Nodes are immutable and may be shared by several parents (a
compact plan is a DAG).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Union

Node = Union["ActionNode", "SenseNode"]
#: What a plan, or the continuation of a node, is: a node, the goal (None) or FAIL.
Plan = Union["ActionNode", "SenseNode", "FailNode", None]
Outcome = tuple[bool, ...]


@dataclass(frozen=True, slots=True)
class FailNode:
    """A leaf where the plan fails: no plan exists for the worlds that reach it."""

    def __repr__(self) -> str:
        return "FAIL"


#: The fail leaf (every fail leaf is this one value).
FAIL = FailNode()


@dataclass(frozen=True, slots=True, eq=False)
class ActionNode:
    """Run ``action`` (``"name arg1 arg2"``, lower case), then ``next`` (``None``: goal)."""

    action: str
    next: Plan

    def __post_init__(self) -> None:
        if not self.action or self.action != self.action.strip():
            raise ValueError(f"bad action label {self.action!r}")


@dataclass(frozen=True, slots=True, eq=False)
class SenseNode:
    """Run sensing ``action`` observing ``observes``; continue on the matching branch.

    Attributes:
        action: the sensing action's label.
        observes: the labels of the observed atoms (``"white-label c"``).
        branches: ``(outcome, sub-plan)`` pairs; an outcome holds one value per observed atom.
    """

    action: str
    observes: tuple[str, ...]
    branches: tuple[tuple[Outcome, Plan], ...]

    def __post_init__(self) -> None:
        if not self.observes:
            raise ValueError(f"sensing action {self.action!r} observes nothing")
        if not self.branches:
            raise ValueError(f"sensing action {self.action!r} has no branch")
        for outcome, _ in self.branches:
            if len(outcome) != len(self.observes):
                raise ValueError(f"outcome {outcome} does not fit {self.observes}")
        if len({o for o, _ in self.branches}) != len(self.branches):
            raise ValueError(f"sensing action {self.action!r} repeats a branch")

    def branch(self, outcome: Outcome) -> tuple[bool, Plan]:
        """Return (found, sub-plan) for ``outcome``."""
        for key, node in self.branches:
            if key == outcome:
                return True, node
        return False, None


def is_leaf(plan: Plan) -> bool:
    """Return whether ``plan`` is a leaf: the goal (``None``) or :data:`FAIL`."""
    return plan is None or isinstance(plan, FailNode)


def iter_nodes(plan: Plan) -> Iterator[Node]:
    """Yield every distinct node of ``plan`` once (depth first, parents before children).

    Leaves (the goal, :data:`FAIL`) are not nodes.
    """
    seen: set[int] = set()
    stack: list[Node] = [] if is_leaf(plan) else [plan]  # type: ignore[list-item]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        yield node
        if isinstance(node, ActionNode):
            if not is_leaf(node.next):
                stack.append(node.next)  # type: ignore[arg-type]
        else:
            stack.extend(
                child  # type: ignore[misc]
                for _, child in reversed(node.branches)
                if not is_leaf(child)
            )


def has_fail(plan: Plan) -> bool:
    """Return whether some path of ``plan`` ends in :data:`FAIL`."""
    if isinstance(plan, FailNode):
        return True
    return any(isinstance(c, FailNode) for n in iter_nodes(plan) for c in _children(n))


@dataclass(frozen=True, slots=True)
class PlanStats:
    """Size figures of a plan: distinct nodes, distinct sensing nodes, longest path."""

    nodes: int
    sensing: int
    depth: int


def plan_stats(plan: Plan) -> PlanStats:
    """Count the distinct nodes and sensing nodes and the depth of ``plan``."""
    nodes = list(iter_nodes(plan))
    depth: dict[int, int] = {}
    for root in nodes:
        stack: list[tuple[Node, bool]] = [(root, False)]
        while stack:
            node, expanded = stack.pop()
            if id(node) in depth:
                continue
            kids: list[Node] = [c for c in _children(node) if not is_leaf(c)]  # type: ignore[misc]
            if expanded:
                depth[id(node)] = 1 + max((depth[id(c)] for c in kids), default=0)
                continue
            stack.append((node, True))
            stack.extend((c, False) for c in kids if id(c) not in depth)
    return PlanStats(
        nodes=len(nodes),
        sensing=sum(isinstance(n, SenseNode) for n in nodes),
        depth=0 if is_leaf(plan) else depth[id(plan)],
    )


def _children(node: Node) -> list[Plan]:
    if isinstance(node, ActionNode):
        return [node.next]
    return [child for _, child in node.branches]
