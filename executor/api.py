"""The Python API for custom domains: PDDL, a world, groundings and skills in; a run out.

:func:`run_problem` plans and runs; :func:`write_report` writes the run's HTML
report (the page ``anchorplan run --report`` writes). The tutorial
``docs/custom-task.md`` goes through both, end to end.

>>> from executor.api import run_problem  # doctest: +SKIP
>>> run_problem(domain, problem, world, grounding=..., descriptions=...)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from executor.configuration import AnchoringConfig
from executor.core.outcome import Outcome
from executor.knowledge import DEFAULT_MAX_REPLANS
from executor.plans import PlanCache
from executor.port import WorldPort
from executor.report.frames import FrameStore
from executor.report.outputs import Outputs
from executor.resolution.priors import Expected, Region
from executor.runner import execute_problem
from executor.skills import SKILLS, Binding, Skill, SkillConfig
from executor.symbols import symbol_table
from executor.trace import Trace

__all__ = ["Expected", "Region", "run_problem", "write_report"]


def run_problem(
    domain: str,
    problem: str,
    world: WorldPort,
    *,
    grounding: Mapping[str, Mapping[str, Mapping[str, Any]]],
    descriptions: Mapping[str, Mapping[str, Any]],
    skills: Mapping[str, Skill] | None = None,
    default_skills: bool = True,
    actions: Mapping[str, str | Binding | tuple[str, tuple[int, ...]]] | None = None,
    mode: str = "absolute",
    skill_config: SkillConfig | None = None,
    expected: Mapping[str, object] | None = None,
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
        skills: Skill name -> skill, added to the default skills
            (:data:`executor.skills.SKILLS`: ``gonear``, ``observe``, ``smell``,
            ``grasp``, ``release``); a name of theirs replaces that one.
        default_skills: False runs with the skills given only.
        actions: Action name -> skill name, ``(skill name, argument positions)``
            or :class:`~executor.skills.Binding`: ``{"look-in": ("observe",
            (1,))}`` runs ``(look-in r1 box)`` as ``observe box``. An action not
            listed runs the skill of its own name.
        mode: ``none``, ``absolute`` or ``relative``.
        skill_config: Parameters of the default skills.
        expected: Where a symbol's object is expected, believed world frame:
            ``(x, y)`` (σ 0.2 m), ``((x, y), sigma)`` or a
            :class:`~executor.resolution.priors.Region`. A hint: Find prefers
            what is near it and looks toward it, yet takes a match elsewhere in
            view that no other symbol's description fits as well. A symbol
            without one that is not in view is searched for (around, then
            from elsewhere: ``anchoring_config``'s ``search``).
        trace: Where to record the run.
        plans: Plan cache (shared between runs).
        max_replans: Replans allowed after failures.
        anchoring_config: Find / Track / Reacquire parameters, constraints,
            prediction, retries, the search (default: the anchoring defaults).

    Returns:
        The outcome (``success``, ``steps``, ``reason``, ``replans``, and
        ``goal``: how each goal atom is known, sensed, inferred or assumed).

    Raises:
        SetupError: Bad PDDL, no plan, actions without a skill (all named at
            once), a skill given the wrong number of arguments, or an object
            without a description, before anything is executed.
        SymbolTableError: A malformed grounding or description table.
    """
    table = {**(SKILLS if default_skills else {}), **(skills or {})}
    _, outcome, _ = execute_problem(
        domain,
        problem,
        world,
        symbol_table(grounding, descriptions),
        purpose="task",
        plans=plans,
        trace=trace,
        skills=table,
        actions=actions,
        mode=mode,
        skill_config=skill_config,
        expected=expected,
        max_replans=max_replans,
        anchoring_config=anchoring_config,
    )
    return outcome


def write_report(
    path: str | Path,
    outcome: Outcome,
    trace: Trace,
    frames: FrameStore | None = None,
    *,
    name: str = "task",
) -> Path:
    """Write the HTML report of a :func:`run_problem` run to ``path``.

    The page ``anchorplan run --report`` writes: the summary, the plans with the
    branch taken, the steps, the images with each percept's box and the symbol
    anchored to it, the anchor timeline. The images are those the world gave
    ``frames`` (made with ``frame_sink=frames``); without it the page has none.

    Args:
        path: The HTML file to write.
        outcome: The run's outcome.
        trace: The run's trace (given to :func:`run_problem`).
        frames: The images the run took, or None.
        name: The task's name (the page's title).

    Returns:
        The path written.

    Raises:
        OutputError: If ``path`` cannot be written (named in the message).
    """
    outputs = Outputs(report=str(path), frames=frames or FrameStore())
    outputs.check()
    summary: dict[str, Any] = {
        "success": outcome.success,
        "steps": outcome.steps,
        "replans": outcome.replans,
        "goal": [g.to_json() for g in outcome.goal],
        "verification": dict(outcome.verification),
    }
    if not outcome.success:
        summary["reason"] = outcome.reason
    status = "ok" if outcome.success else "failed"
    outputs.write(trace.records, summary, scenario=name, status=status)
    return Path(path)
