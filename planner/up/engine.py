"""anchorplan as a unified-planning engine: ``OneshotPlanner(name="anchorplan")``.

``import planner`` puts the engine into unified-planning's engine table
(:mod:`planner.up.table`), so every environment built afterwards has it::

    import planner
    with OneshotPlanner(name="anchorplan") as engine:
        result = engine.solve(contingent_problem)  # result.plan: a ContingentPlan

:func:`register_engine` adds it to an environment built before (``factory.add_engine``).

The engine declares the problem kinds it supports (:meth:`AnchorplanEngine.supported_kind`),
so ``OneshotPlanner(problem_kind=problem.kind)`` picks it for a contingent problem.
"""

from __future__ import annotations

from typing import IO, Any

from unified_planning.engines import (
    Credits,
    Engine,
    PlanGenerationResult,
    PlanGenerationResultStatus,
)
from unified_planning.engines.mixins import OneshotPlannerMixin
from unified_planning.environment import Environment, get_environment
from unified_planning.model import AbstractProblem, Problem, ProblemKind
from unified_planning.model.problem_kind_versioning import LATEST_PROBLEM_KIND_VERSION
from unified_planning.plans import ContingentPlan

from planner.classical.engines import DEFAULT_ENGINE, EngineUnavailable
from planner.grounding.ground import GroundingError
from planner.solve import Status, solve
from planner.up.plans import to_contingent_plan
from planner.up.table import ENGINE_NAME

_CREDITS = Credits(
    name="anchorplan",
    author="the anchorplan authors",
    contact="the anchorplan repository",
    website="",
    license="",
    short_description="Offline contingent planner: per-branch replanning over beliefs.",
    long_description=(
        "Conditional plans for contingent problems (hidden initial facts, sensing "
        "actions), built by replanning with a classical engine for sample worlds "
        "and validated on the initial worlds."
    ),
)

#: unified-planning status of each :class:`planner.solve.Status`.
_STATUS = {
    Status.SOLVED: PlanGenerationResultStatus.SOLVED_SATISFICING,
    Status.TIMEOUT: PlanGenerationResultStatus.TIMEOUT,
    Status.ERROR: PlanGenerationResultStatus.INTERNAL_ERROR,
}

#: The problem features anchorplan plans for (see ``planner/README.md``).
SUPPORTED_FEATURES = {
    "PROBLEM_CLASS": ("ACTION_BASED", "CONTINGENT"),
    "TYPING": ("FLAT_TYPING", "HIERARCHICAL_TYPING"),
    "CONDITIONS_KIND": (
        "NEGATIVE_CONDITIONS",
        "DISJUNCTIVE_CONDITIONS",
        "EQUALITIES",
        "EXISTENTIAL_CONDITIONS",
        "UNIVERSAL_CONDITIONS",
    ),
    "EFFECTS_KIND": (
        "CONDITIONAL_EFFECTS",
        "FORALL_EFFECTS",
        "STATIC_FLUENTS_IN_OBJECT_ASSIGNMENTS",
        "FLUENTS_IN_OBJECT_ASSIGNMENTS",
        "STATIC_FLUENTS_IN_BOOLEAN_ASSIGNMENTS",
        "FLUENTS_IN_BOOLEAN_ASSIGNMENTS",
    ),
    "FLUENTS_TYPE": ("OBJECT_FLUENTS",),
    "INITIAL_STATE": ("UNDEFINED_INITIAL_SYMBOLIC",),
}


class AnchorplanEngine(Engine, OneshotPlannerMixin):
    """The contingent planner behind unified-planning's ``OneshotPlanner`` interface.

    Args:
        classical: the classical engine anchorplan calls (a key of
            ``planner.classical.calls.ENGINES``), given as ``params={"classical": ...}``.
        allow_fail: end the beliefs whose worlds admit no plan in a fail leaf
            (``planner.solve(..., allow_fail=True)``) instead of declaring the problem
            unsolvable.

    ``solve(problem, timeout=...)`` bounds the whole call (60 s when not given); the
    ``heuristic`` and ``output_stream`` arguments are not used.
    """

    def __init__(self, classical: str = DEFAULT_ENGINE, allow_fail: bool = False):
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        self.classical = classical
        self.allow_fail = allow_fail

    @property
    def name(self) -> str:
        """Return the engine's name."""
        return ENGINE_NAME

    @staticmethod
    def supported_kind() -> ProblemKind:
        """Return the problem kinds anchorplan plans for."""
        kind = ProblemKind(version=LATEST_PROBLEM_KIND_VERSION)
        for group, features in SUPPORTED_FEATURES.items():
            setter = getattr(kind, f"set_{group.lower()}")
            for feature in features:
                setter(feature)
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        """Return whether ``problem_kind`` uses only supported features."""
        return problem_kind <= AnchorplanEngine.supported_kind()

    @staticmethod
    def get_credits(**kwargs: Any) -> Credits | None:
        """Return the credits unified-planning prints when the engine is used."""
        return _CREDITS

    def _solve(
        self,
        problem: AbstractProblem,
        heuristic: Any = None,
        timeout: float | None = None,
        output_stream: IO[str] | None = None,
    ) -> PlanGenerationResult:
        assert isinstance(problem, Problem)
        kwargs: dict[str, Any] = {"engine": self.classical}
        if timeout is not None:
            kwargs["timeout"] = timeout
        if self.allow_fail:
            kwargs["allow_fail"] = True
        try:
            result = solve(problem, **kwargs)
        except (GroundingError, EngineUnavailable) as error:
            return PlanGenerationResult(
                PlanGenerationResultStatus.UNSUPPORTED_PROBLEM,
                None,
                self.name,
                log_messages=[_log(str(error))],
            )
        if result.status is Status.UNSOLVABLE:
            status = (
                PlanGenerationResultStatus.UNSOLVABLE_PROVEN
                if result.proven
                else PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY
            )
        else:
            status = _STATUS[result.status]
        plan = None
        if result.status is Status.SOLVED:
            plan = (
                ContingentPlan(None, problem.environment)  # the goal holds initially
                if result.plan is None
                else to_contingent_plan(result.plan, problem)
            )
        metrics = {
            "engine": result.engine,
            "time_s": f"{result.time_s:.3f}",
            "nodes": str(result.nodes),
            "classical_calls": str(result.classical_calls),
            "searched": str(result.searched),
            "worlds": str(result.worlds),
            "failed_worlds": str(result.failed_worlds),
        }
        logs = [_log(result.message)] if result.message else None
        return PlanGenerationResult(
            status, plan, self.name, metrics=metrics, log_messages=logs
        )


def _log(text: str):  # type: ignore[no-untyped-def]
    from unified_planning.engines.results import LogLevel, LogMessage

    return LogMessage(LogLevel.INFO, text)


def register_engine(environment: Environment | None = None) -> None:
    """Add ``"anchorplan"`` to an environment's engine factory (idempotent).

    Environments built after ``import planner`` have it already; this is for one built
    before, or one whose factory was configured without it.

    Args:
        environment: the unified-planning environment (default: the global one).
    """
    factory = (environment or get_environment()).factory
    if ENGINE_NAME not in factory.engines:
        factory.add_engine(ENGINE_NAME, __name__, AnchorplanEngine.__name__)
