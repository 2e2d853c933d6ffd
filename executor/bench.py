"""Executor overhead per plan step, with the world's and the planner's time taken out.

The plan is built by hand (no planning time) and run on the scripted double behind
a port that times every world call; the overhead is the rest: resolving symbols
(Find, Track, Reacquire), the percept adapter, the skills' own work, the context
rules and the trace. Times are CPU seconds of this process, so other load on the
machine does not inflate them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import worlds
from executor.core.config import ExecutorConfig
from executor.core.executor import Executor
from executor.double import ScriptedObject, ScriptedWorld
from executor.skills import SkillConfig
from executor.symbols import symbol_table
from executor.verification import PHASES
from planner import ActionNode, SenseNode

_GROUNDING: dict[str, dict[str, dict[str, object]]] = {
    "box": {
        "small": {
            "attribute": "size",
            "membership": "trapezoid",
            "params": (0, 0, 0.5, 0.7),
        },
        "red": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (-30, -10, 10, 30),
            "period": 360.0,
        },
        "tagged": {"attribute": "label", "membership": "flag", "params": (0.5,)},
    }
}


class TimedPort:
    """A world port that adds up the time spent inside the world."""

    def __init__(self, world: ScriptedWorld) -> None:
        self.world = world
        self.counters = world.counters
        self.seconds = 0.0

    @property
    def time(self) -> float:
        """World time."""
        return self.world.time

    def pose_belief(self) -> worlds.Pose2D:
        """Return the pose belief (timed)."""
        start = time.process_time()
        try:
            return self.world.pose_belief()
        finally:
            self.seconds += time.process_time() - start

    def apply(self, command: worlds.Command) -> worlds.CommandResult:
        """Carry out a command (timed)."""
        start = time.process_time()
        try:
            return self.world.apply(command)
        finally:
            self.seconds += time.process_time() - start

    def sense(self, request: worlds.SenseRequest) -> tuple[worlds.Percept, ...]:
        """Acquire (timed)."""
        start = time.process_time()
        try:
            return self.world.sense(request)
        finally:
            self.seconds += time.process_time() - start


@dataclass(frozen=True, slots=True)
class BenchResult:
    """Figures of one benchmark run."""

    steps: int
    runs: int
    total_s: float
    world_s: float

    @property
    def overhead_ms_per_step(self) -> float:
        """Return the executor's own milliseconds per plan step."""
        return 1000.0 * (self.total_s - self.world_s) / self.steps


def chain_plan(n: int) -> ActionNode:
    """Return the plan: visit box i, read its tag (false) and go on, n boxes in all.

    Raises:
        ValueError: If ``n`` < 2.
    """
    if n < 2:
        raise ValueError(f"need two or more boxes, got {n}")
    node: ActionNode | None = ActionNode(f"gonear b{n - 1}", None)
    for i in reversed(range(n - 1)):
        sense = SenseNode(
            f"observe b{i}", (f"tagged b{i}",), (((True,), None), ((False,), node))
        )
        node = ActionNode(f"gonear b{i}", sense)
    assert node is not None
    return node


def run_bench(boxes: int = 3, runs: int = 50) -> BenchResult:
    """Run the chain plan ``runs`` times over ``boxes`` boxes on the double.

    Raises:
        ValueError: If a parameter is too small or a run fails.
    """
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    plan = chain_plan(boxes)
    descriptions = {
        f"b{i}": {"type": "box", "predicates": frozenset({"small", "red"})}
        for i in range(boxes)
    }
    table = symbol_table(_GROUNDING, descriptions)
    total = world_s = 0.0
    steps = 0
    for _ in range(runs):
        objects = [
            ScriptedObject(
                f"b{i}",
                "box",
                (4.0, 0.5 * (i - boxes / 2), 0.3),
                {"size": 0.3, "hue": 5.0},
                label=i == boxes - 1,
            )
            for i in range(boxes)
        ]
        port = TimedPort(ScriptedWorld(objects, fov_deg=120.0))
        config = ExecutorConfig(skill_config=SkillConfig(default_standoff=1.0))
        executor = Executor(port, table, config, phases=PHASES)
        start = time.process_time()
        outcome = executor.execute(plan)
        total += time.process_time() - start
        if not outcome.success:
            raise ValueError(f"benchmark run failed: {outcome.reason}")
        world_s += port.seconds
        steps += outcome.steps
    return BenchResult(steps, runs, total, world_s)
