"""Run a registered scenario: make its world, plan its task, execute, report."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import anchoring
import planner
import worlds
from executor.execute import Executor, SetupError
from executor.knowledge import KnowledgeBase, KnowledgeError
from executor.scenarios import SCENARIOS, ScenarioSpec
from executor.skills import SkillConfig
from executor.skillsets import SKILL_SETS
from executor.symbols import SymbolTable, symbol_table
from executor.trace import Trace
from executor.traffic_run import TrafficExtension


class Extension(Protocol):
    """A scenario's own executor set-up and extra report figures."""

    def make_executor(self, world: Any, table: SymbolTable, **kwargs: Any) -> Executor:
        """Return the executor to run (as ``Executor(world, table, **kwargs)``)."""

    def results(self) -> dict[str, Any]:
        """Return extra keys of the run's JSON, once the run is over."""


#: Scenario name -> its extension, built as ``(world, mode=..., constraint=...)``.
EXTENSIONS: dict[str, Callable[..., Extension]] = {"traffic": TrafficExtension}


@dataclass(frozen=True, slots=True)
class RunReport:
    """The outcome of one scenario run (the ``--json`` object, plus the account)."""

    scenario: str
    seed: int
    mode: str
    success: bool
    steps: int
    mv_operations: int
    replans: int
    anchoring: Mapping[str, int]
    reason: str = ""
    plan: str = ""
    hand_camera: int = 0
    failed_acquisitions: int = 0
    extra: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of the issue (and ``reason`` when it failed).

        ``mv_operations`` counts the head camera's (stereo) acquisitions, failed
        ones included; the hand camera's fine approaches are ``hand_camera``;
        the skill set may add keys (the library's ``holder_variance``).
        """
        data: dict[str, Any] = {
            "scenario": self.scenario,
            "seed": self.seed,
            "mode": self.mode,
            "success": self.success,
            "steps": self.steps,
            "mv_operations": self.mv_operations,
            "replans": self.replans,
            "anchoring": dict(self.anchoring),
            "hand_camera": self.hand_camera,
            "failed_acquisitions": self.failed_acquisitions,
            **self.extra,
        }
        if not self.success:
            data["reason"] = self.reason
        return data


class PlanCache:
    """Plans by PDDL text: a plan does not depend on the seed, so runs share it.

    Args:
        engine: The planner's classical engine.
        timeout: Seconds per planning call.
    """

    def __init__(self, engine: str = planner.DEFAULT_ENGINE, timeout: float = 60.0):
        self.engine = engine
        self.timeout = timeout
        self._plans: dict[tuple[str, str], planner.Node | None] = {}

    def __call__(self, domain: str, problem: str) -> planner.Node | None:
        """Return the conditional plan of a problem given as text.

        Raises:
            SetupError: If the problem does not parse or has no plan.
        """
        key = (domain, problem)
        if key not in self._plans:
            try:
                parsed = planner.read_problem_text(domain, problem)
            except planner.PddlError as error:
                raise SetupError(f"bad PDDL: {error}") from None
            result = planner.solve(parsed, engine=self.engine, timeout=self.timeout)
            if result.status is not planner.Status.SOLVED:
                raise SetupError(f"no plan: {result.status.value}: {result.message}")
            self._plans[key] = result.plan
        return self._plans[key]


def scenario_texts(spec: ScenarioSpec, world: worlds.Scenario) -> tuple[str, str]:
    """Return the (domain, problem) text a scenario plans."""
    domain_file, _ = world.pddl_files()
    domain = Path(domain_file).read_text(encoding="utf-8")
    problem = spec.task or world.problem_text()
    return domain, problem


def world_params(
    spec: ScenarioSpec, options: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """Return the world's parameters: the scenario's, overridden by run options.

    Options: ``books`` (the library world's ``n``), ``carts``, and
    ``detection_failure`` (the head camera's ``failure_probability``).

    Raises:
        SetupError: If the scenario does not take an option given, or its value
            is out of range.
    """
    params: dict[str, Any] = dict(spec.world_params)
    for name, value in (options or {}).items():
        if value is None:
            continue
        if name not in spec.options:
            takes = ", ".join(spec.options) or "none"
            raise SetupError(
                f"this scenario takes no --{name.replace('_', '-')} "
                f"(its options: {takes})"
            )
        if name == "books":
            params["n"] = value
        elif name == "carts":
            params["carts"] = value
        elif name == "detection_failure":
            camera = worlds.WORLDS[spec.world].default_camera()  # type: ignore[attr-defined]
            try:
                params["camera"] = replace(camera, failure_probability=value)
            except ValueError as error:
                raise SetupError(str(error)) from None
    return params


def run_scenario(
    name: str,
    seed: int = 0,
    mode: str = "absolute",
    *,
    trace: Trace | None = None,
    gui: bool = False,
    plans: PlanCache | None = None,
    on_plan: Callable[[planner.Node | None], None] | None = None,
    options: Mapping[str, Any] | None = None,
    constraint: bool = True,
    frame_sink: worlds.FrameSink | None = None,
) -> RunReport:
    """Plan and run one scenario for one seed.

    Args:
        name: A key of :data:`SCENARIOS`.
        seed: The world's seed.
        mode: Anchoring mode.
        trace: Where to record the run.
        gui: Open the pybullet GUI (headless without a display).
        plans: Plan cache to share between runs.
        on_plan: Called with the plan before execution starts.
        options: Run options the scenario takes (see :func:`world_params`).
        constraint: Use the scenario's symbolic constraints (traffic: the road
            topology); False measures what happens without them.
        frame_sink: Given every camera image the world renders (for a report
            or a recording); None keeps no image.

    Raises:
        SetupError: For an unknown scenario, a plan that cannot be executed, a
            problem without a plan, or a bad option.
    """
    spec = scenario(name)
    params = world_params(spec, options)
    if frame_sink is not None:
        params["frame_sink"] = frame_sink
    try:
        world = worlds.make_world(spec.world, seed=seed, gui=gui, **params)
    except ValueError as error:
        raise SetupError(str(error)) from None
    with world:
        return run_in_world(
            name,
            world,
            seed,
            mode,
            trace=trace,
            plans=plans,
            on_plan=on_plan,
            constraint=constraint,
        )


def scenario(name: str) -> ScenarioSpec:
    """Return the spec of scenario ``name``.

    Raises:
        SetupError: If no scenario has that name.
    """
    spec = SCENARIOS.get(name)
    if spec is None:
        raise SetupError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    return spec


def run_in_world(
    name: str,
    world: worlds.Scenario,
    seed: int,
    mode: str = "absolute",
    *,
    trace: Trace | None = None,
    plans: PlanCache | None = None,
    on_plan: Callable[[planner.Node | None], None] | None = None,
    constraint: bool = True,
) -> RunReport:
    """Run scenario ``name`` in a world the caller made (and will close).

    Raises:
        SetupError: As :func:`run_scenario`, or ``constraint=False`` for a
            scenario without symbolic constraints.
    """
    spec = scenario(name)
    build = EXTENSIONS.get(name)
    if build is None and not constraint:
        raise SetupError(f"scenario {name!r} has no symbolic constraint to switch off")
    extension = (
        None if build is None else build(world, mode=mode, constraint=constraint)
    )
    trace = trace or Trace()
    plans = plans or PlanCache()
    domain, problem = scenario_texts(spec, world)
    plan = plans(domain, problem)
    trace.emit("plan", world.time, purpose=name, plan=_lisp(plan))
    if on_plan is not None:
        on_plan(plan)
    table = symbol_table(
        world.grounding(), {**world.descriptions(), **spec.descriptions}
    )
    try:
        knowledge = KnowledgeBase(domain, problem)
    except KnowledgeError as error:
        raise SetupError(str(error)) from None
    skill_set = SKILL_SETS[spec.skills]()
    make = Executor if extension is None else extension.make_executor
    executor = make(
        world,
        table,
        skills=skill_set.skills,
        mode=mode,
        skill_config=SkillConfig(standoff=spec.standoff),
        trace=trace,
        expected=world.expected_positions(),
        solver=plans,
        knowledge=knowledge,
        retries=spec.retries,
        reacquire_params=None
        if spec.signature is None
        else anchoring.ReacquireParams(signature_tolerances=dict(spec.signature)),
    )
    outcome = executor.execute(plan)
    counters = world.counters
    return RunReport(
        scenario=name,
        seed=seed,
        mode=mode,
        success=outcome.success,
        steps=outcome.steps,
        mv_operations=sum(counters.camera.values()),
        replans=outcome.replans,
        anchoring=dict(executor.resolver.counts),
        reason=outcome.reason,
        plan=_lisp(plan),
        hand_camera=sum(counters.hand_camera.values()),
        failed_acquisitions=sum(counters.failed.values()),
        extra={
            **skill_set.report(),
            **({} if extension is None else extension.results()),
        },
    )


def _lisp(plan: planner.Node | None) -> str:
    return planner.to_lisp(plan) if plan is not None else "()"
