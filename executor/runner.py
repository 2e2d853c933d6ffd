"""Run a plan in a world: the one run assembly, and running a scenario.

:func:`execute_problem` is the assembly every run goes through (the scenarios here
and :func:`executor.api.run_problem` for custom domains): plan the problem, state
its knowledge base, build the executor with its whole configuration, execute.
:func:`run_in_world` and :func:`run_scenario` run a scenario, given its record
(:class:`executor.scenario.Scenario`; the command line looks it up in
:data:`executor.scenarios.SCENARIOS`), with it and make its report.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import planner
import worlds
from executor.arguments import flag_of
from executor.configuration import AnchoringConfig
from executor.core.config import ExecutorConfig
from executor.core.executor import Executor
from executor.core.outcome import GoalAtom, Outcome
from executor.errors import SetupError
from executor.knowledge import KnowledgeBase, KnowledgeError
from executor.plans import PlanCache, plan_text
from executor.port import WorldPort
from executor.scenario import RunOption, Scenario, load
from executor.skills import Skill, SkillConfig, SkillSet
from executor.symbols import SymbolTable, symbol_table
from executor.trace import Trace
from executor.verification import PHASES

__all__ = [
    "Extension",
    "PlanCache",
    "RunReport",
    "execute_problem",
    "extension_params",
    "run_in_world",
    "run_scenario",
    "world_params",
]


class Extension(Protocol):
    """What a scenario adds to a run that needs its world, and its extra figures.

    Built as ``(world, mode=..., **keywords)``, the keywords those of the run
    options that set one (traffic's ``--no-constraint``: ``constraint=False``;
    see ``Scenario.extension`` and ``RunOption.extension_param``).
    """

    @property
    def skills(self) -> Mapping[str, Skill]:
        """Return skills added to the scenario's skill table."""

    @property
    def map_symbols(self) -> Mapping[str, tuple[float, float]]:
        """Return symbols anchored to map coordinates."""

    def anchoring_config(self, base: AnchoringConfig) -> AnchoringConfig:
        """Return the scenario's anchoring configuration with the world's hooks."""

    def results(self) -> dict[str, Any]:
        """Return extra keys of the run's JSON, once the run is over."""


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
    goal: tuple[GoalAtom, ...] = ()
    verification: Mapping[str, int] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Return the JSON object of the run (and ``reason`` when it failed).

        ``mv_operations`` counts the head camera's (stereo) acquisitions, failed
        ones included; the hand camera's fine approaches are ``hand_camera``;
        the skill set may add keys (the library's ``holder_variance``).
        ``goal`` says how each goal atom is known (sensed, inferred, assumed);
        ``verification`` what verifying cost (its head-camera acquisitions and
        steps are not in ``mv_operations`` and ``steps``: counted here apart).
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
            "goal": [g.to_json() for g in self.goal],
            "verification": dict(self.verification),
        }
        if not self.success:
            data["reason"] = self.reason
        return data


def taken_options(
    spec: Scenario, options: Mapping[str, Any] | None
) -> list[tuple[RunOption, Any]]:
    """Return each run option given (not None) with the value it sets.

    Raises:
        SetupError: If the scenario (or its world, for a fault knob) does not
            take an option given, or a value is outside the option's own bounds
            (its flag's, for ``options=`` given in Python).
    """
    refused = spec.untaken(options or {})
    if refused is not None:
        raise SetupError(refused)
    taken = []
    for name, value in (options or {}).items():
        if value is None:
            continue
        option = spec.option(name)
        check = getattr(option.type, "check", None)
        if check is not None and option.fault_field is None and not option.flag:
            try:
                value = check(value)
            except ValueError as error:
                raise SetupError(f"{name} {error}") from None
        taken.append((option, option.value(value)))
    return taken


def world_params(
    spec: Scenario, options: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """Return the world's parameters: the scenario's, overridden by run options.

    Options are the names of the scenario's own run options (``Scenario.options``:
    the library's ``books`` sets its world's ``n``) and of the fault knobs
    (:data:`executor.scenario.RUN_OPTIONS`, from :data:`worlds.knobs.KNOBS`:
    they make the world's ``worlds.Faults``). None values are ignored, and so
    are the options that set an extension's keyword (:func:`extension_params`).

    Raises:
        SetupError: If the scenario (or its world, for a fault knob) does not
            take an option given, or its value is out of range.
    """
    params: dict[str, Any] = dict(spec.world_params)
    knobs: dict[str, Any] = {}
    for option, value in taken_options(spec, options):
        if option.fault_field is not None:
            knobs[option.fault_field] = value
        elif option.world_param is not None:
            try:
                params[option.world_param] = option.world_value(value, spec)
            except ValueError as error:
                raise SetupError(str(error)) from None
    if knobs:
        base = params.get("faults") or worlds.Faults()
        try:
            params["faults"] = base.replace(**knobs)
        except ValueError as error:
            raise SetupError(f"{error} ({flag_list(knobs)})") from None
    return params


def extension_params(
    spec: Scenario, options: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """Return the keywords the run options give the scenario's extension.

    Raises:
        SetupError: As :func:`world_params`.
    """
    return {
        option.extension_param: value
        for option, value in taken_options(spec, options)
        if option.extension_param is not None
    }


def flag_list(knobs: Mapping[str, Any]) -> str:
    """Return the command-line flags of fault knobs, for a message.

    >>> flag_list({"miss": 0.3, "noise_scale": 2.0})
    '--miss 0.3 --noise-scale 2.0'
    """
    return " ".join(f"{flag_of(k)} {v}" for k, v in knobs.items())


def run_scenario(
    spec: Scenario,
    seed: int = 0,
    mode: str = "absolute",
    *,
    trace: Trace | None = None,
    gui: bool = False,
    plans: PlanCache | None = None,
    on_plan: Callable[[planner.Node | None], None] | None = None,
    options: Mapping[str, Any] | None = None,
    frame_sink: worlds.FrameSink | None = None,
) -> RunReport:
    """Plan and run one scenario for one seed.

    Args:
        spec: The scenario's record.
        seed: The world's seed.
        mode: Anchoring mode.
        trace: Where to record the run.
        gui: Open the pybullet GUI (headless without a display).
        plans: Plan cache to share between runs.
        on_plan: Called with the plan before execution starts.
        options: Run options the scenario takes (see :func:`world_params`):
            ``{"books": 3}``, ``{"no_constraint": True}`` (traffic without its
            road-topology constraint, to measure what it prevents).
        frame_sink: Given every camera image the world renders (for a report
            or a recording); None keeps no image.

    Raises:
        SetupError: For a plan that cannot be executed, a problem without a
            plan, or a bad option.
    """
    params = world_params(spec, options)
    if frame_sink is not None:
        params["frame_sink"] = frame_sink
    try:
        world = spec.make_world(seed=seed, gui=gui, **params)
    except ValueError as error:
        raise SetupError(str(error)) from None
    with world:
        return run_in_world(
            spec,
            world,
            seed,
            mode,
            trace=trace,
            plans=plans,
            on_plan=on_plan,
            options=options,
        )


def run_in_world(
    spec: Scenario,
    world: worlds.Scenario,
    seed: int,
    mode: str = "absolute",
    *,
    trace: Trace | None = None,
    plans: PlanCache | None = None,
    on_plan: Callable[[planner.Node | None], None] | None = None,
    options: Mapping[str, Any] | None = None,
) -> RunReport:
    """Run the scenario of record ``spec`` in a world the caller made (and will close).

    ``options`` are the run's options (see :func:`run_scenario`); the world was
    made with their world parameters, and those that set an extension keyword
    are given to the extension here.

    Raises:
        SetupError: As :func:`run_scenario`.
    """
    name = spec.name
    keywords = extension_params(spec, options)
    extension: Extension | None = (
        None
        if spec.extension is None
        else load(spec.extension)(world, mode=mode, **keywords)
    )
    domain, problem = spec.texts(world)
    table = symbol_table(
        world.grounding(), {**world.descriptions(), **spec.descriptions}
    )
    # The skills know the robot as its world publishes it (the arm's reach).
    skill_set: SkillSet = load(spec.skills)(world.robot_config)
    arm = world.robot_config.arm
    config: AnchoringConfig = (
        AnchoringConfig() if spec.anchoring is None else load(spec.anchoring)
    )
    skills: dict[str, Skill] = dict(skill_set.skills)
    if extension is not None:
        skills.update(extension.skills)
        config = extension.anchoring_config(config)
    executor, outcome, plan = execute_problem(
        domain,
        problem,
        world,
        table,
        purpose=name,
        plans=plans,
        trace=trace,
        on_plan=on_plan,
        skills=skills,
        actions=spec.actions,
        mode=mode,
        skill_config=SkillConfig(
            standoff=spec.standoff,
            label_side=spec.label_side,
            grasp_tolerance=None if arm is None else arm.tolerance,
        ),
        expected=world.expected_positions(),
        anchoring_config=config,
        map_symbols=None if extension is None else extension.map_symbols,
        allow_fail=spec.allow_fail,
    )
    counters = world.counters
    return RunReport(
        scenario=name,
        seed=seed,
        mode=mode,
        success=outcome.success,
        steps=outcome.steps,
        # The paper's count: verification's acquisitions are reported apart.
        mv_operations=sum(counters.camera.values())
        - outcome.verification.get("acquisitions", 0),
        replans=outcome.replans,
        anchoring=dict(executor.resolver.counts),
        reason=outcome.reason,
        plan=plan_text(plan),
        hand_camera=sum(counters.hand_camera.values()),
        failed_acquisitions=sum(counters.failed.values()),
        goal=outcome.goal,
        verification=outcome.verification,
        extra={
            **skill_set.report(),
            **({} if extension is None else extension.results()),
        },
    )


def execute_problem(
    domain: str,
    problem: str,
    world: WorldPort,
    table: SymbolTable,
    *,
    purpose: str,
    plans: PlanCache | None = None,
    trace: Trace | None = None,
    on_plan: Callable[[planner.Node | None], None] | None = None,
    allow_fail: bool = False,
    **options: Any,
) -> tuple[Executor, Outcome, planner.Node | None]:
    """Plan a problem and carry the plan out in ``world``: the one run assembly.

    Args:
        domain: Domain text.
        problem: Problem text.
        world: The world port.
        table: Groundings and descriptions of the symbols.
        purpose: What the plan is for, in the trace (the scenario's name).
        plans: Plan cache (shared between runs); a fresh one by default.
        trace: Where to record the run; a fresh one by default.
        on_plan: Called with the plan before execution starts.
        allow_fail: Plan with ``(:fail)`` leaves where the problem's worlds admit
            no plan (the run fails there, see :class:`~executor.core.outcome.PlanFailed`).
        **options: The rest of the run's configuration, the fields of
            :class:`~executor.core.config.ExecutorConfig` (skills, actions,
            mode, anchoring_config, ...); None values take the defaults.

    Returns:
        The executor (for its counters), the outcome and the plan.

    Raises:
        SetupError: Bad PDDL, no plan, or a plan that cannot be executed.
    """
    plans = plans or PlanCache()
    trace = trace or Trace()
    plan = plans(domain, problem, allow_fail=allow_fail)
    try:
        knowledge = KnowledgeBase(domain, problem)
    except KnowledgeError as error:
        raise SetupError(str(error)) from None
    trace.emit("plan", world.time, purpose=purpose, plan=plan_text(plan))
    if on_plan is not None:
        on_plan(plan)
    given = {k: v for k, v in options.items() if v is not None}
    config = ExecutorConfig(solver=plans, **given)
    executor = Executor(
        world, table, config, knowledge=knowledge, trace=trace, phases=PHASES
    )
    return executor, executor.execute(plan), plan
