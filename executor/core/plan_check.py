"""Whether a plan can be carried out at all, checked before its first step.

Every action needs a skill that takes its arguments, and every object a skill
needs anchored a perceptual description (map symbols aside). ``--mode accuracy``
also needs every such skill to state the accuracy it needs of those objects.
"""

from __future__ import annotations

from collections.abc import Mapping

import planner
from executor.core.config import ExecutorConfig
from executor.errors import SetupError
from executor.plans import plan_symbols
from executor.skills.binding import split_atom
from executor.skills.contract import Skill, SkillError
from executor.symbols import SymbolTable, SymbolTableError
from planner.plan import iter_nodes


def check_plan(
    plan: planner.Node | None,
    config: ExecutorConfig,
    skills: Mapping[str, Skill],
    table: SymbolTable,
) -> None:
    """Check that every action has a skill and every symbol a description.

    Args:
        plan: The plan (a sub-plan too).
        config: The run's configuration (its action table, mode, map symbols).
        skills: The skills the plan would run with.
        table: The symbols known so far.

    Raises:
        SetupError: Naming every action without a skill at once, or the
            first action whose skill takes other arguments, or the first
            object that cannot be anchored.
    """
    names, _ = plan_symbols(plan)
    binding = config.binding
    missing = sorted(n for n in names if binding(n).skill not in skills)
    if missing:
        listed = ", ".join(
            repr(n) if binding(n).skill == n else f"{n!r} (as {binding(n).skill!r})"
            for n in missing
        )
        raise SetupError(
            f"no skill registered for action{'s' if len(missing) > 1 else ''} "
            f"{listed} (registered: {', '.join(sorted(skills))})"
        )
    anchored: set[str] = set()
    unstated: set[str] = set()
    for node in iter_nodes(plan):
        name, args = split_atom(node.action)
        bound = binding(name)
        skill = skills[bound.skill]
        try:
            skill_args = bound.skill_args(args)
            if skill.arity is not None and len(skill_args) != skill.arity:
                raise SkillError(
                    f"skill {bound.skill!r} takes {skill.arity} argument(s), "
                    f"given {len(skill_args)}"
                )
            needed = skill.anchored(skill_args)
            anchored.update(s for s, _ in needed)
        except SkillError as error:
            raise SetupError(f"action {node.action!r}: {error}") from None
        if needed and not (skill.needs is not None and skill.needs.stated):
            unstated.add(bound.skill)
    if config.mode == "accuracy" and unstated:
        raise SetupError(
            "--mode accuracy: skill(s) "
            f"{', '.join(map(repr, sorted(unstated)))} state no tolerance for "
            "the objects they need (Needs.tolerances)"
        )
    # Only what a skill needs anchored must have a perceptual description.
    for symbol in sorted(s for s in anchored if config.needs_description(s)):
        try:
            table.description(symbol)
        except SymbolTableError as error:
            raise SetupError(str(error)) from None
