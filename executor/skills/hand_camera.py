"""The hand camera as a skill uses it: one image around a point, and what it used.

:func:`hand_look` takes one hand-camera image (a point beyond the arm's reach is a
failed skill, not a crash); :func:`hand_anchored` traces which percept a skill
grounded a symbol on, so a report labels that box; :func:`near_anchor` says
whether a hand-camera percept may be of the object an anchor places (a grasp
closes only on such a one); :func:`closed_on` compares what the gripper camera
sees in the hand after a grasp with the percept the grasp aimed at ("what did
I close on").
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

import anchoring
import worlds
from anchoring.kalman import gate_threshold, mahalanobis2
from executor.percepts import convert
from executor.resolution.places import SAME_PLACE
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


#: A hand-camera percept may be of the anchored object when their planar squared
#: Mahalanobis distance, under the sum of both position covariances, is within
#: this quantile of chi-square (2 degrees of freedom).
NEAR_GATE = 0.999


def near_anchor(anchor: anchoring.Anchor, percept: anchoring.Percept) -> bool:
    """Return True if ``percept`` (believed world frame) may be of ``anchor``'s object.

    Within :data:`~executor.resolution.places.SAME_PLACE` of the anchor's
    estimate, or within the :data:`NEAR_GATE` quantile of the two positions'
    uncertainty (a head-camera estimate from far, under a noisy camera). A
    look-alike standing elsewhere on the table is neither: the object anchored
    is not where the anchor says (a person moved it, unseen), and closing on
    what the hand camera sees there would grasp another object under the
    anchor's identity.

    >>> import numpy as np
    >>> cup = anchoring.Percept("hand_camera:1", "hand_camera", 0.0,
    ...     {"position": (1.0, 0.2, 0.8)}, {"position": np.eye(3) * 1e-4})
    >>> state = anchoring.SpatialState(np.array([1.0, -0.2, 0.8, 0, 0, 0]), np.eye(6) * 1e-3)
    >>> anchor = anchoring.Anchor("cup", anchoring.the("cup"), None, {}, state,
    ...     0.0, 0.0, anchoring.AnchorStatus.GROUNDED)
    >>> near_anchor(anchor, cup)  # 0.4 m off, the estimate's sigma 3 cm
    False
    >>> near_anchor(anchor.evolve(state=anchoring.SpatialState(state.x, np.eye(6) * 0.04)), cup)
    True
    """
    cov = _summed_cov(anchor, percept)
    if cov is None:
        return True  # nothing to compare: the closest one in view is taken
    delta = _delta(anchor, percept)
    if float(np.hypot(*delta)) < SAME_PLACE:
        return True
    return float(mahalanobis2(delta, cov)) <= gate_threshold(NEAR_GATE, 2)


def anchor_distance2(anchor: anchoring.Anchor, percept: anchoring.Percept) -> float:
    """Return the planar squared Mahalanobis distance of ``percept`` from ``anchor``.

    Under the sum of both position covariances; infinite when either has no
    position.

    >>> import numpy as np
    >>> cup = anchoring.Percept("hand_camera:1", "hand_camera", 0.0,
    ...     {"position": (1.0, 0.1, 0.8)}, {"position": np.eye(3) * 0.005})
    >>> state = anchoring.SpatialState(np.array([1.0, 0.0, 0.8, 0, 0, 0]), np.eye(6) * 0.005)
    >>> anchor = anchoring.Anchor("cup", anchoring.the("cup"), None, {}, state,
    ...     0.0, 0.0, anchoring.AnchorStatus.GROUNDED)
    >>> round(anchor_distance2(anchor, cup), 6)  # 0.1 m off, sigma 0.1 m in all
    1.0
    """
    cov = _summed_cov(anchor, percept)
    if cov is None:
        return math.inf
    delta = _delta(anchor, percept)
    return float(mahalanobis2(delta, cov))


def anchor_log_density(anchor: anchoring.Anchor, percept: anchoring.Percept) -> float:
    """Return the log density of ``percept``'s planar position under ``anchor``'s.

    The Gaussian of the two positions' difference, under the sum of both
    covariances (``-inf`` when either has no position): a percept whose own
    position is vague (an object at the image's edge, partly in view) has a
    low density wherever it lies, so it cannot outweigh a sharp percept at
    the anchor's estimate.

    >>> import numpy as np
    >>> state = anchoring.SpatialState(np.array([1.0, 0.0, 0.8, 0, 0, 0]), np.eye(6) * 1e-3)
    >>> anchor = anchoring.Anchor("cup", anchoring.the("cup"), None, {}, state,
    ...     0.0, 0.0, anchoring.AnchorStatus.GROUNDED)
    >>> sharp = anchoring.Percept("hand_camera:1", "hand_camera", 0.0,
    ...     {"position": (1.0, 0.01, 0.8)}, {"position": np.eye(3) * 1e-5})
    >>> vague = anchoring.Percept("hand_camera:2", "hand_camera", 0.0,
    ...     {"position": (1.0, 0.45, 0.8)}, {"position": np.eye(3) * 0.16})
    >>> anchor_distance2(anchor, vague) < 2.0  # within the gate by distance alone
    True
    >>> told_apart(anchor_log_density(anchor, sharp), anchor_log_density(anchor, vague))
    True
    """
    cov = _summed_cov(anchor, percept)
    if cov is None:
        return -math.inf
    squared = float(mahalanobis2(_delta(anchor, percept), cov))
    _, logdet = np.linalg.slogdet(cov)
    return -0.5 * (squared + float(logdet)) - math.log(2.0 * math.pi)


def _summed_cov(
    anchor: anchoring.Anchor, percept: anchoring.Percept
) -> np.ndarray | None:
    if anchor.state is None or percept.attributes.get("position") is None:
        return None
    cov = np.asarray(anchor.state.position_cov, dtype=float)[:2, :2]
    own = percept.covariances.get("position")
    if own is not None:
        cov = cov + np.asarray(own, dtype=float)[:2, :2]
    return cov


def _delta(anchor: anchoring.Anchor, percept: anchoring.Percept) -> np.ndarray:
    assert anchor.state is not None
    position = np.asarray(percept.attributes["position"], dtype=float)
    return position[:2] - anchor.state.position[:2]


#: Two look-alikes the hand camera sees within an anchor's uncertainty are told
#: apart by position only when the one nearer the estimate is this much likelier
#: to be the anchored object (equal priors, Gaussian position errors: the ratio
#: of their densities under the anchor's, :func:`anchor_log_density`). The
#: anchor's covariance after an approach is a conservative one (inflated for the
#: robot's move), so the true odds are better than these.
TOLD_APART_ODDS = 9.0


def told_apart(nearer: float, other: float) -> bool:
    """Say whether log densities ``nearer`` and ``other`` single the nearer one out.

    The odds of the nearer percept being the anchored object against the other,
    ``exp(nearer - other)``, must reach :data:`TOLD_APART_ODDS`.

    >>> told_apart(-1.0, -4.0), told_apart(-1.0, -2.5), told_apart(-2.0, -math.inf)
    (True, False, True)
    """
    return nearer - other >= math.log(TOLD_APART_ODDS)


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


#: Most further hand-camera looks a grasp takes, each from straight above its
#: estimate so far, before it closes.
GRASP_LOOKS = 3

#: The probability with which a grasp's estimate must lie within the arm's
#: tolerance (:func:`fine_enough`) for no further look to be taken.
GRASP_LEVEL = 0.999


def centred(
    ctx: SkillContext,
    category: str,
    first: worlds.Percept,
    fits: Callable[[worlds.Percept], bool],
) -> tuple[worlds.Percept, tuple[float, float, float]]:
    """Return the finest look at ``first``'s object and the point to close on.

    While the estimate may lie beyond the arm's tolerance (the skill config's
    ``grasp_tolerance``; none given, no further look; :func:`fine_enough`
    at :data:`GRASP_LEVEL`, on the estimate's covariance: an object at the
    image's edge, partly in view, its region's centroid centimetres off, says
    so), the hand camera looks again from straight above the estimate, the
    object then whole in view, up to :data:`GRASP_LOOKS` times. Each look's
    percept nearest the estimate (one that ``fits``, within
    :data:`~executor.resolution.places.SAME_PLACE`) is one more independent
    measurement of the object: the estimate is the looks' inverse-covariance
    weighted mean (a look partly in view weighs little), its covariance their
    combined one. Positions are robot-frame: the base does not move between
    looks. At default settings one whole look is fine enough: no further look.

    Returns:
        The look with the smallest uncertainty (what the hand is to hold looks
        like it) and the estimate.
    """
    looks = [first]
    point, cov = _fused(looks)
    tolerance = ctx.skill_config.grasp_tolerance
    for _ in range(GRASP_LOOKS):
        if tolerance is None or fine_enough([cov], tolerance, GRASP_LEVEL):
            break
        try:
            seen = hand_look(ctx, category, (point[0], point[1], point[2]))
        except SkillError:
            break
        distances = ((float(np.hypot(*(p.position[:2] - point[:2]))), p) for p in seen)
        close = [(d, p) for d, p in distances if d < SAME_PLACE and fits(p)]
        if not close:
            break
        looks.append(min(close, key=lambda item: item[0])[1])
        point, cov = _fused(looks)
    finest = min(looks, key=lambda look: float(np.linalg.det(_planar_cov(look))))
    return finest, (float(point[0]), float(point[1]), float(point[2]))


def _fused(looks: list[worlds.Percept]) -> tuple[np.ndarray, np.ndarray]:
    """Return the inverse-covariance weighted mean of the looks, and its planar covariance.

    >>> a = worlds.Percept(1, "hand_camera", 0.0, worlds.Technique.STEREO, "cup",
    ...     {}, (0.40, 0.0, 0.8), ((1e-4, 0, 0), (0, 1e-4, 0), (0, 0, 1e-4)))
    >>> b = worlds.Percept(2, "hand_camera", 0.0, worlds.Technique.STEREO, "cup",
    ...     {}, (0.42, 0.0, 0.8), ((1e-4, 0, 0), (0, 1e-4, 0), (0, 0, 1e-4)))
    >>> point, cov = _fused([a, b])
    >>> point.round(3).tolist(), cov.diagonal().round(6).tolist()
    ([0.41, 0.0, 0.8], [5e-05, 5e-05])
    """
    information = np.zeros((3, 3))
    weighted = np.zeros(3)
    for look in looks:
        inverse = np.linalg.inv(np.asarray(look.position_cov, dtype=float))
        information += inverse
        weighted += inverse @ np.asarray(look.position, dtype=float)
    cov = np.linalg.inv(information)
    return cov @ weighted, cov[:2, :2]


def _planar_cov(percept: worlds.Percept) -> np.ndarray:
    return np.asarray(percept.position_cov, dtype=float)[:2, :2]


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
