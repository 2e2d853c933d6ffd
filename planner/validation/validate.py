"""Validate a conditional plan: exactly at the belief level, and world by world as a check.

The verdict is the belief-level check (:mod:`planner.validation.belief_check`): every step's
precondition known in its belief, every sensing step informative (unless it has effects, taken
for them) and with a branch per outcome (read after its effects), the goal known at every leaf.
It is exact for any number of worlds and linear in the plan. As a cross-check the plan is also
executed in the initial worlds themselves: all of them while there are at most ``max_worlds``
(2^16 by default), beyond that a seeded uniform sample of ``min(max_worlds, SAMPLE)``; the
report says which was done. Worlds that follow the same path form the belief of that path; a
sensing node whose outcome is the same in every world of the path's belief is reported too (a
plan must never sense what it already knows, unless for the sensing action's effects). A fail
leaf (``(:fail)``) is accepted only in a world that truly has no plan: search in that world's
states (:mod:`planner.validation.dead_ends`) must show that no state reachable from its initial
state satisfies the goal. That is decided world by world (the belief-level check lets fail
leaves through), so beyond ``max_worlds`` it holds on the sample only.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.belief.factored import (
    count_worlds,
    initial_belief,
    iter_worlds,
    sample_worlds,
)
from planner.belief.progression import outcome
from planner.grounding.ground import GroundTask
from planner.plan import ActionNode, FailNode, Plan, SenseNode, has_fail
from planner.validation.belief_check import BeliefChecker, BeliefFailure
from planner.validation.dead_ends import has_plan

DEFAULT_MAX_WORLDS = 1 << 16
#: Worlds executed as the cross-check when there are more than ``max_worlds``.
SAMPLE = 1024


@dataclass(frozen=True, slots=True)
class WorldFailure:
    """Where the plan failed in one world.

    Attributes:
        world: index of the world among those checked.
        step: number of plan steps executed before the failure (0 = the first step).
        action: the plan action at the failure, or ``None`` at a goal leaf.
        reason: why it failed.
    """

    world: int
    step: int
    action: str | None
    reason: str


@dataclass(frozen=True, slots=True)
class ValidationReport:
    """Outcome of :func:`validate`.

    Attributes:
        total_worlds: initial worlds admitted by the constraints.
        checked: worlds executed (the cross-check; 0 when ``max_worlds`` is 0).
        sampled: whether ``checked`` is a seeded sample rather than all worlds.
        reached: worlds in which the goal was reached.
        failures: one entry per failing world, plus sensing-known-outcome findings.
        belief_failure: the first failure of the belief-level check (``None``: valid).
        failed: worlds that end in a fail leaf and truly have no plan (accepted).
    """

    total_worlds: int
    checked: int
    sampled: bool
    reached: int
    failures: tuple[WorldFailure, ...]
    belief_failure: BeliefFailure | None = None
    failed: int = 0

    @property
    def valid(self) -> bool:
        """Return whether the plan is valid at the belief level and in every world run."""
        return self.belief_failure is None and not self.failures

    @property
    def cross_check(self) -> str:
        """Return ``"all"``, ``"sample"`` or ``"none"``: which worlds were executed."""
        if not self.checked:
            return "none"
        return "sample" if self.sampled else "all"

    def first_failure(self) -> WorldFailure | None:
        """Return the failure at the earliest step (the first bad step), if any.

        A failure of the belief-level check alone (no world run fails) is returned with
        ``world`` -1.
        """
        first = min(self.failures, key=lambda f: (f.step, f.world), default=None)
        if first is None and self.belief_failure is not None:
            b = self.belief_failure
            return WorldFailure(-1, b.step, b.action, b.reason)
        return first


def validate(
    task: GroundTask,
    plan: Plan,
    max_worlds: int = DEFAULT_MAX_WORLDS,
    seed: int = 0,
) -> ValidationReport:
    """Check ``plan`` on the initial belief of ``task``, and execute it in its worlds.

    Args:
        task: the ground task (see :func:`planner.grounding.ground.ground`).
        plan: the conditional plan.
        max_worlds: execute all worlds up to this many, else a seeded sample of
            ``min(max_worlds, SAMPLE)``; 0 runs the belief-level check alone.
        seed: seed of the sample.

    Returns:
        The report; ``report.valid`` tells whether the plan works.

    Raises:
        ValueError: for a negative ``max_worlds``.
    """
    if max_worlds < 0:
        raise ValueError(f"max_worlds must be at least 0, not {max_worlds}")
    total = count_worlds(task)
    belief_failure = (
        BeliefChecker(task, fail_ok=lambda b: True).check(plan, initial_belief(task))
        if total
        else None
    )
    if belief_failure is None and not max_worlds and has_fail(plan):
        belief_failure = BeliefFailure(
            0, None, "fail leaves are checked world by world, and max_worlds is 0"
        )
    sampled = total > max_worlds
    worlds = _worlds_to_run(task, max_worlds, sampled, seed)
    failures: list[WorldFailure] = []
    reached = failed = 0
    acts = task.actions
    solvable: dict[int, bool | None] = {}  # initial state -> has a plan (None: unknown)
    stack: list[tuple[Plan, list[tuple[int, int]], int]] = [
        (plan, list(enumerate(worlds)), 0)
    ]
    while stack:
        node, group, step = stack.pop()
        if isinstance(node, FailNode):
            failed += _fail_leaf(task, worlds, group, step, solvable, failures)
            continue
        if node is None:
            for w, s in group:
                if task.goal_test(s):
                    reached += 1
                else:
                    failures.append(
                        WorldFailure(w, step, None, "the goal does not hold")
                    )
            continue
        index = task.by_label.get(node.action)
        if index is None:
            failures.extend(
                WorldFailure(w, step, node.action, "unknown or never applicable action")
                for w, _ in group
            )
            continue
        action = acts[index]
        ok: list[tuple[int, int]] = []
        for w, s in group:
            if action.test(s):
                ok.append((w, s))
            else:
                failures.append(
                    WorldFailure(w, step, node.action, "precondition does not hold")
                )
        if isinstance(node, ActionNode):
            if action.is_sensing:
                failures.extend(
                    WorldFailure(
                        w, step, node.action, "sensing action without branches"
                    )
                    for w, _ in ok
                )
                continue
            if ok:
                stack.append(
                    (node.next, [(w, action.apply(s)) for w, s in ok], step + 1)
                )
            continue
        stack.extend(_sense(task, action, node, ok, step, sampled, failures))
    return ValidationReport(
        total_worlds=total,
        checked=len(worlds),
        sampled=sampled,
        reached=reached,
        failures=tuple(sorted(failures, key=lambda f: (f.world, f.step))),
        belief_failure=belief_failure,
        failed=failed,
    )


def _worlds_to_run(
    task: GroundTask, max_worlds: int, sampled: bool, seed: int
) -> list[int]:
    """Return the initial states to execute: none, a seeded sample, or all."""
    if not max_worlds:
        return []
    if sampled:
        import numpy as np  # only a sample needs it: not paid by every validation

        return sample_worlds(task, min(max_worlds, SAMPLE), np.random.default_rng(seed))
    return list(iter_worlds(task))


def _fail_leaf(  # type: ignore[no-untyped-def]
    task: GroundTask,
    worlds: list[int],
    group,
    step: int,
    solvable: dict[int, bool | None],
    failures: list[WorldFailure],
) -> int:
    """Check a ``(:fail)`` leaf in each world of ``group``: right only where no plan exists.

    Returns:
        How many worlds truly end here (their initial state has no plan); the others
        are added to ``failures``.
    """
    failed = 0
    for w, _ in group:
        start = worlds[w]
        if start not in solvable:
            solvable[start] = has_plan(task, start)
        verdict = solvable[start]
        if verdict is False:
            failed += 1
            continue
        reason = (
            "the plan fails in a world that has a plan"
            if verdict
            else "the plan fails where no plan could be ruled out (search limit)"
        )
        failures.append(WorldFailure(w, step, None, reason))
    return failed


def _sense(  # type: ignore[no-untyped-def]
    task: GroundTask,
    action,
    node: SenseNode,
    ok: list[tuple[int, int]],
    step: int,
    sampled: bool,
    failures: list[WorldFailure],
) -> list[tuple[Plan, list[tuple[int, int]], int]]:
    """Split the worlds ``ok`` at a sensing node by what they observe.

    Returns:
        The branches to go on with, each with its worlds; mismatches are added to
        ``failures``.
    """
    out: list[tuple[Plan, list[tuple[int, int]], int]] = []
    if not _observes_match(task, action, node):
        failures.extend(
            WorldFailure(
                w, step, node.action, "observes other atoms than the action senses"
            )
            for w, _ in ok
        )
        return out
    parts: dict[tuple[bool, ...], list[tuple[int, int]]] = {}
    for w, s in ok:
        after = action.apply(s)  # the effects first, then what it observes
        parts.setdefault(outcome(action, after), []).append((w, after))
    if len(parts) == 1 and len(ok) > 1 and not sampled and not action.has_effects:
        w0 = ok[0][0]
        failures.append(
            WorldFailure(w0, step, node.action, "senses an outcome already known")
        )
    for key, members in parts.items():
        found, child = node.branch(key)
        if not found:
            failures.extend(
                WorldFailure(w, step, node.action, f"no branch for observation {key}")
                for w, _ in members
            )
            continue
        out.append((child, members, step + 1))
    return out


def _observes_match(task: GroundTask, action, node: SenseNode) -> bool:  # type: ignore[no-untyped-def]
    return tuple(task.atom_label(a) for a in action.observes) == node.observes
