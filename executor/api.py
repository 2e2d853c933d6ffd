"""The Python API for custom domains: PDDL, a world, groundings and skills in; a run out.

>>> from executor.api import run_problem  # doctest: +SKIP
>>> run_problem(domain, problem, world, grounding=..., descriptions=...)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from executor.execute import Executor, Outcome, SetupError
from executor.knowledge import DEFAULT_MAX_REPLANS, KnowledgeBase, KnowledgeError
from executor.port import WorldPort
from executor.runner import PlanCache
from executor.skills import Skill, SkillConfig
from executor.symbols import symbol_table
from executor.trace import Trace


def run_problem(
    domain: str,
    problem: str,
    world: WorldPort,
    *,
    grounding: Mapping[str, Mapping[str, Mapping[str, Any]]],
    descriptions: Mapping[str, Mapping[str, Any]],
    skills: Mapping[str, Skill] | None = None,
    mode: str = "absolute",
    skill_config: SkillConfig | None = None,
    expected: Mapping[str, tuple[float, float]] | None = None,
    trace: Trace | None = None,
    plans: PlanCache | None = None,
    max_replans: int = DEFAULT_MAX_REPLANS,
) -> Outcome:
    """Plan a contingent PDDL problem and carry the plan out in ``world``.

    Args:
        domain: Domain text.
        problem: Problem text.
        world: Any world port (a ``worlds`` world, the scripted double, yours).
        grounding: ``type -> predicate -> {"attribute", "membership", "params"}``.
        descriptions: ``symbol -> {"type", "predicates"}``.
        skills: Action name -> skill (default: :data:`executor.skills.SKILLS`).
        mode: ``none``, ``absolute`` or ``relative``.
        skill_config: Parameters of the default skills.
        expected: Prior (x, y) per symbol, looked toward when it is not in view.
        trace: Where to record the run.
        plans: Plan cache (shared between runs).
        max_replans: Replans allowed after failures.

    Returns:
        The outcome (``success``, ``steps``, ``reason``, ``replans``).

    Raises:
        SetupError: Bad PDDL, no plan, an action without a skill or an object
            without a description, before anything is executed.
        SymbolTableError: A malformed grounding or description table.
    """
    plans = plans or PlanCache()
    plan = plans(domain, problem)
    try:
        knowledge = KnowledgeBase(domain, problem)
    except KnowledgeError as error:
        raise SetupError(str(error)) from None
    executor = Executor(
        world,
        symbol_table(grounding, descriptions),
        skills=skills,
        mode=mode,
        skill_config=skill_config,
        trace=trace,
        expected=expected,
        solver=plans,
        knowledge=knowledge,
        max_replans=max_replans,
    )
    if trace is not None:
        trace.emit("plan", world.time, purpose="task", plan=plan_text(plan))
    return executor.execute(plan)


def plan_text(plan: object) -> str:
    """Return a plan in the seed paper's Lisp form."""
    import planner

    return planner.to_lisp(plan) if plan is not None else "()"  # type: ignore[arg-type]
