"""The hand camera as a skill uses it: one image around a point, and what it used.

:func:`hand_look` takes one hand-camera image (a point beyond the arm's reach is a
failed skill, not a crash); :func:`hand_anchored` traces which percept a skill
grounded a symbol on, so a report labels that box; :func:`closed_on` compares
what the gripper camera sees in the hand after a grasp with the percept the
grasp aimed at ("what did I close on").
"""

from __future__ import annotations

import math

import numpy as np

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


#: A grasped object looks like the one aimed at when its hue is within this
#: many degrees (both saturated) and its saturation and value within
#: :data:`SAME_SHADE`.
SAME_HUE = 30.0
#: See :data:`SAME_HUE`.
SAME_SHADE = 0.3


def closed_on(aimed: worlds.Percept, held: worlds.Percept | None) -> str | None:
    """Return why the held object is not the one aimed at, or None if it looks so.

    ``held`` is the gripper camera's percept after the grasp (the world's
    ``CommandResult.observation``); None (nothing seen in the hand) is no
    contradiction by itself: the grasp's own success says something is held.

    >>> a = worlds.Percept(1, "hand_camera", 0.0, worlds.Technique.STEREO, "cup",
    ...     {"hue": 200.0, "saturation": 0.7, "value": 0.7}, (0, 0, 0),
    ...     ((0, 0, 0), (0, 0, 0), (0, 0, 0)))
    >>> closed_on(a, a) is None
    True
    >>> b = worlds.Percept(2, "gripper", 0.0, worlds.Technique.STEREO, "held",
    ...     {"hue": 20.0, "saturation": 0.7, "value": 0.7}, (0, 0, 0),
    ...     ((0, 0, 0), (0, 0, 0), (0, 0, 0)))
    >>> closed_on(a, b)
    'the hand holds something of hue 20°, not 200° as aimed at'
    """
    if held is None:
        return None
    a, h = aimed.attributes, held.attributes
    if min(a.get("saturation", 0.0), h.get("saturation", 0.0)) >= 0.25:
        gap = abs((a["hue"] - h["hue"] + 180.0) % 360.0 - 180.0)
        if gap > SAME_HUE:
            return (
                f"the hand holds something of hue {h['hue']:.0f}°, not "
                f"{a['hue']:.0f}° as aimed at"
            )
    for key in ("saturation", "value"):
        if key in a and key in h and abs(a[key] - h[key]) > SAME_SHADE:
            return (
                f"the hand holds something of {key} {h[key]:.2f}, not "
                f"{a[key]:.2f} as aimed at"
            )
    return None


def fine_enough(covs: list[np.ndarray], tolerance: float, level: float) -> bool:
    """Say whether the mean of independent looks lies within ``tolerance`` at ``level``.

    The mean of ``n`` looks has covariance ``Σ̄ = Σ Σᵢ / n²``; its radial error
    is within ``r`` with probability at least ``1 − exp(−r² / 2λ)`` (Rayleigh,
    ``λ`` the largest eigenvalue of ``Σ̄``: conservative for an elongated one).

    >>> look = np.diag([4e-6, 4e-6])  # σ = 2 mm
    >>> fine_enough([look], 0.01, 0.999), fine_enough([4 * look], 0.01, 0.999)
    (True, False)
    >>> fine_enough([4 * look] * 3, 0.01, 0.999)
    True
    """
    mean = np.sum(covs, axis=0) / len(covs) ** 2
    largest = float(np.linalg.eigvalsh(mean)[-1])
    return bool(tolerance**2 >= -2.0 * largest * math.log(1.0 - level))
