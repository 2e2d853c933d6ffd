"""The hand camera as a skill uses it: one image around a point, and what it used.

:func:`hand_look` takes one hand-camera image (a point beyond the arm's reach is a
failed skill, not a crash); :func:`hand_anchored` traces which percept a skill
grounded a symbol on, so a report labels that box.
"""

from __future__ import annotations

import anchoring
import worlds
from executor.percepts import convert
from executor.skills.contract import SkillContext, SkillError


def hand_anchored(ctx: SkillContext, symbol: str, percept: worlds.Percept) -> None:
    """Trace that a skill grounded ``symbol`` on one hand-camera percept.

    The record names the percept (a report labels its box with the symbol) and
    its match degree against the symbol's description, or None for a symbol
    described by no predicate (a book: told apart by where it is).
    """
    description = ctx.table.descriptions.get(symbol)
    match = None
    if description is not None:
        seen = convert(percept, ctx.world.pose_belief(), ctx.table.vectors)
        result = anchoring.match(description, seen.attributes, ctx.table.grounding)
        match = [result.necessity, result.possibility]
    ctx.trace.emit(
        "anchoring",
        ctx.world.time,
        operation="hand",
        symbol=symbol,
        percept=f"{percept.sensor}:{percept.percept_id}",
        match=match,
    )


def hand_look(
    ctx: SkillContext, category: str, point: tuple[float, float, float]
) -> tuple[worlds.Percept, ...]:
    """Take one hand-camera image around ``point`` (robot frame) and trace it.

    Raises:
        SkillError: If the point is beyond the arm's reach (the world refuses the
            request): no fine approach from here, a failed skill, not a crash.
    """
    try:
        raw = ctx.world.sense(worlds.HandCameraRequest(category, point))
    except ValueError as error:
        raise SkillError(f"fine approach impossible: {error}") from None
    ctx.trace.emit(
        "acquisition",
        ctx.world.time,
        sensor="hand_camera",
        category=category,
        percepts=len(raw),
    )
    return raw
