"""The Python API for custom domains: PDDL, a world, groundings and skills in; a run out.

>>> from executor.api import run_problem  # doctest: +SKIP
>>> run_problem(domain, problem, world, grounding=..., descriptions=...)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from executor.configuration import AnchoringConfig
from executor.core.outcome import Outcome
from executor.knowledge import DEFAULT_MAX_REPLANS
from executor.plans import PlanCache
from executor.port import WorldPort
from executor.runner import execute_problem
from executor.skills import Binding, Skill, SkillConfig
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
    actions: Mapping[str, str | Binding | tuple[str, tuple[int, ...]]] | None = None,
    mode: str = "absolute",
    skill_config: SkillConfig | None = None,
    expected: Mapping[str, tuple[float, float]] | None = None,
    trace: Trace | None = None,
    plans: PlanCache | None = None,
    max_replans: int = DEFAULT_MAX_REPLANS,
    anchoring_config: AnchoringConfig | None = None,
) -> Outcome:
    """Plan a contingent PDDL problem and carry the plan out in ``world``.

    Args:
        domain: Domain text.
        problem: Problem text.
        world: Any world port (a ``worlds`` world, the scripted double, yours).
        grounding: ``type -> predicate -> {"attribute", "membership", "params"}``.
        descriptions: ``symbol -> {"type", "predicates"}``.
        skills: Skill name -> skill (default: :data:`executor.skills.SKILLS`).
        actions: Action name -> skill name, ``(skill name, argument positions)``
            or :class:`~executor.skills.Binding`: ``{"look-in": ("observe",
            (1,))}`` runs ``(look-in r1 box)`` as ``observe box``. An action not
            listed runs the skill of its own name.
        mode: ``none``, ``absolute`` or ``relative``.
        skill_config: Parameters of the default skills.
        expected: Prior (x, y) per symbol, looked toward when it is not in view.
        trace: Where to record the run.
        plans: Plan cache (shared between runs).
        max_replans: Replans allowed after failures.
        anchoring_config: Find / Track / Reacquire parameters, constraints,
            prediction, retries (default: the anchoring defaults).

    Returns:
        The outcome (``success``, ``steps``, ``reason``, ``replans``).

    Raises:
        SetupError: Bad PDDL, no plan, actions without a skill (all named at
            once), a skill given the wrong number of arguments, or an object
            without a description, before anything is executed.
        SymbolTableError: A malformed grounding or description table.
    """
    _, outcome, _ = execute_problem(
        domain,
        problem,
        world,
        symbol_table(grounding, descriptions),
        purpose="task",
        plans=plans,
        trace=trace,
        skills=skills,
        actions=actions,
        mode=mode,
        skill_config=skill_config,
        expected=expected,
        max_replans=max_replans,
        anchoring_config=anchoring_config,
    )
    return outcome
