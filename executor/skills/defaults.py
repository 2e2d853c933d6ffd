"""The default skills :data:`SKILLS`: drive near, read a label, smell, grasp, release.

Each is a plain function of a :class:`~executor.skills.contract.SkillContext` and
a :class:`~executor.skills.contract.SkillCall`; a sensing skill computes the
truth of each observed atom by the predicate grounding on what the sensor
measured (:func:`truth_of`), and its degree as evidence
(:func:`~executor.skills.evidence.evidence_of`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

import anchoring
import worlds
from executor.percepts import convert, to_robot_frame
from executor.resolution.viewpoints import VIEWPOINTS_DEG, around, bearing
from executor.skills.binding import split_atom
from executor.skills.contract import (
    Skill,
    SkillCall,
    SkillContext,
    SkillError,
    SkillResult,
    SkillSet,
)
from executor.skills.evidence import evidence_of
from executor.skills.hand_camera import (
    anchor_log_density,
    centred,
    closed_on,
    near_anchor,
    told_apart,
)
from executor.skills.label_face import FACE, face_unread, read_from
from executor.symbols import SymbolTable

#: Degree at or above which an observed fuzzy predicate counts as true.
TRUTH_THRESHOLD = 0.5

#: A stand-off pose this close to the robot's (m, rad) is already reached.
ALREADY_THERE_M = 0.03
ALREADY_THERE_RAD = math.radians(3.0)


def truth_of(atom: str, percept: anchoring.Percept, table: SymbolTable) -> bool | None:
    """Return the truth of a unary ``atom`` on a percept, or None if not known.

    None when the percept does not carry the attribute, or when the grounding
    declares the value unknown (a NaN degree: a learned model's novel reading).

    Raises:
        SkillError: If the atom is not unary.
    """
    predicate, args = split_atom(atom)
    if len(args) != 1:
        raise SkillError(f"cannot observe the non-unary atom {atom!r}")
    grounding = table.grounding.lookup(predicate, table.types.get(args[0]))
    value = percept.attributes.get(grounding.attribute)
    if value is None:
        return None
    degree = grounding.degree(value)
    if math.isnan(degree):
        return None  # a learned grounding that does not know this reading
    return degree >= TRUTH_THRESHOLD


def position_of(call: SkillCall, symbol: str) -> np.ndarray:
    """Return the position of ``symbol``'s anchor in the call, as floats.

    Raises:
        SkillError: If the anchor has no position (the step fails, the run
            replans; it is no crash).
    """
    anchor = call.anchors[symbol]
    if anchor.position is None:
        raise SkillError(f"the anchor of {symbol} has no position")
    return np.asarray(anchor.position, dtype=float)


def standoff_pose(
    robot: tuple[float, float], target: tuple[float, float], distance: float
) -> worlds.Pose2D:
    """Return the pose ``distance`` short of ``target`` on the line of sight, facing it.

    >>> p = standoff_pose((0.0, 0.0), (3.0, 0.0), 1.0)
    >>> round(p.x, 6), round(p.y, 6), round(p.yaw, 6)
    (2.0, 0.0, 0.0)
    """
    dx, dy = target[0] - robot[0], target[1] - robot[1]
    norm = math.hypot(dx, dy)
    u = (dx / norm, dy / norm) if norm > 1e-9 else (1.0, 0.0)
    # p = t - d û, heading û
    return worlds.Pose2D(
        target[0] - distance * u[0], target[1] - distance * u[1], math.atan2(u[1], u[0])
    )


def gonear(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Drive to a stand-off pose in front of the object (line of sight), facing it."""
    (symbol,) = call.args
    target = position_of(call, symbol)
    pose = ctx.world.pose_belief()
    standoff = ctx.skill_config.standoff_for(ctx.table.types[symbol])
    goal = standoff_pose(
        (pose.x, pose.y), (float(target[0]), float(target[1])), standoff
    )
    if (
        math.hypot(goal.x - pose.x, goal.y - pose.y) < ALREADY_THERE_M
        and abs(math.remainder(goal.yaw - pose.yaw, math.tau)) < ALREADY_THERE_RAD
    ):
        # Not moving keeps the anchors current (no new image is needed).
        return SkillResult(True, "already there")
    result = ctx.world.apply(worlds.MoveTo(goal))
    if not result.success:
        return SkillResult(False, result.message or "the base did not move")
    return SkillResult(True, f"stand-off {standoff:.2f} m", moved=True)


def observe(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Read the close-range feature (the label) of the object in the current image.

    When the current image does not show the object (a miss, something between
    the camera and it), the robot looks from the viewpoints around it
    (:data:`~executor.skills.viewpoints.VIEWPOINTS_DEG`, at its stand-off,
    facing it) until one shows it. When the camera cannot read it from here
    (the object cut by the image border, beyond reading range, or a noisy
    image), the robot drives once more to the stand-off from the object's
    position in the current image, a close view's estimate, and reads again
    from there; standing there already, a step of the plan reads from a nearer
    or farther stand-off (:data:`READ_AGAIN_AT`); a verification's reading does
    not (the goal check looks again its own way: it detects the object again,
    then moves around it).
    """
    (symbol,) = call.args
    percept = ctx.current_percept(symbol)
    if percept is None:
        percept, tried = _from_around(ctx, call, symbol)
        if percept is None:
            return SkillResult(
                False,
                f"{symbol} is not in the current image, nor in the images from "
                f"{tried} other viewpoint(s)",
                moved=tried > 0,
            )
        return replace(_observe_seen(ctx, call, symbol, percept), moved=True)
    return _observe_seen(ctx, call, symbol, percept)


def _from_around(
    ctx: SkillContext, call: SkillCall, symbol: str
) -> tuple[anchoring.Percept | None, int]:
    """Look at ``symbol`` from the viewpoints around its anchor, in turn.

    Returns:
        Its percept in the first image that shows it (or None), and how many
        viewpoints the robot drove to.
    """
    target = position_of(call, symbol)
    centre = (float(target[0]), float(target[1]))
    standoff = ctx.skill_config.standoff_for(ctx.table.types[symbol])
    origin = bearing(centre, ctx.world.pose_belief())
    tried = 0
    for offset in VIEWPOINTS_DEG:
        goal = around(centre, standoff, origin + math.radians(offset))
        if not ctx.world.apply(worlds.MoveTo(goal)).success:
            continue
        tried += 1
        percept = ctx.current_percept(symbol)
        if percept is not None:
            return percept, tried
    return None, tried


#: Stand-offs, as shares of the object's, from which a step of the plan reads a
#: label it cannot read from the stand-off it stands at, in turn (on the line of
#: sight: the same face, nearer and farther; a face seen from another side may
#: be one without the label).
READ_AGAIN_AT = (0.8, 1.25)


def _observe_seen(
    ctx: SkillContext, call: SkillCall, symbol: str, percept: anchoring.Percept
) -> SkillResult:
    """Read the feature on ``percept``; unreadable, again from another stand-off.

    The robot drives to the stand-off from the object's position in the current
    image (a close view's estimate), on the line of sight or, when the reading
    saw a face other than the one toward its type's label side, or saw it at a
    steep angle (:attr:`SkillConfig.label_side`,
    :func:`~executor.skills.label_face.read_from`), on the line from that side,
    and reads again; when it stands there
    already (a replan would read from the same spot), a step of the plan
    (:attr:`SkillCall.planned`) reads from the first stand-off of
    :data:`READ_AGAIN_AT` it does not stand at.
    """
    result = _observations(ctx, call, percept, "camera")
    seen = percept.position()
    if result.success or result.nothing or seen is None:
        return result
    kind = ctx.table.types[symbol]
    standoff = ctx.skill_config.standoff_for(kind)
    side = ctx.skill_config.label_side_of(kind)
    target = (float(seen[0]), float(seen[1]))
    for share in (1.0, *READ_AGAIN_AT) if call.planned else (1.0,):
        pose = ctx.world.pose_belief()
        face = percept.attributes.get(FACE)
        faced = None if face is None else float(face)  # type: ignore[arg-type]
        origin = read_from((pose.x, pose.y), target, side, faced)
        goal = standoff_pose(origin, target, share * standoff)
        if math.hypot(goal.x - pose.x, goal.y - pose.y) < ALREADY_THERE_M:
            continue  # the stand-off is here: another look would see the same
        if not ctx.world.apply(worlds.MoveTo(goal)).success:
            return result
        again = ctx.current_percept(symbol)  # a new image from there
        if again is None:
            where = "closer" if share == 1.0 else f"{share * standoff:.2f} m"
            return SkillResult(
                False,
                f"{symbol} is not in the image from the {where} stand-off",
                moved=True,
            )
        return replace(_observations(ctx, call, again, "camera"), moved=True)
    return result


def smell(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Take one electronic-nose reading near the object.

    The nose reads the air where it stands, whatever the symbol's anchor says:
    the result says where that was (``at``, the nose's believed place).
    """
    readings = ctx.world.sense(worlds.NoseRequest())
    ctx.trace.emit(
        "acquisition",
        ctx.world.time,
        sensor="nose",
        percepts=1,
        reading=dict(readings[0].attributes),
    )
    pose = ctx.world.pose_belief()
    percept = convert(readings[0], pose, ctx.table.vectors)
    result = _observations(ctx, call, percept, "nose")
    where = percept.position()
    if where is None:
        return result
    return replace(result, at=(float(where[0]), float(where[1])))


def _observations(
    ctx: SkillContext, call: SkillCall, percept: anchoring.Percept, sensor: str
) -> SkillResult:
    values: dict[str, bool] = {}
    degrees: dict[str, float] = {}
    nothing = False
    for atom in call.observes:
        degrees[atom], empty = evidence_of(atom, percept, ctx.table)
        nothing = nothing or empty
    for atom in call.observes:
        truth = truth_of(atom, percept, ctx.table)
        unread = None if truth is not False else _label_unread(ctx, atom, percept)
        if truth is None or unread is not None:
            why = "senses nothing there to measure" if nothing else "could not measure"
            because = "" if unread is None else f": {unread}"
            return SkillResult(
                False,
                f"the {sensor} {why} {atom}{because}",
                degrees=degrees,
                nothing=nothing,
            )
        values[atom] = truth
    return SkillResult(True, observations=values, degrees=degrees)


def _label_unread(
    ctx: SkillContext, atom: str, percept: anchoring.Percept
) -> str | None:
    """Return why a false reading of a label atom is not measured, or None.

    A reader's *no label* on a face other than the label's
    (:func:`~executor.skills.label_face.face_unread`) says nothing of the label.
    """
    predicate, args = split_atom(atom)
    kind = ctx.table.types.get(args[0]) if len(args) == 1 else None
    grounding = ctx.table.grounding.lookup(predicate, kind)
    if grounding.attribute != "label" or kind is None:
        return None
    return face_unread(percept, ctx.skill_config.label_side_of(kind))


def grasp(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Send the gripper to the object: hand-camera fine approach, then close."""
    (symbol,) = call.args
    pose = ctx.world.pose_belief()
    estimate = to_robot_frame(position_of(call, symbol), pose)
    category = ctx.table.types[symbol]
    try:
        seen = ctx.world.sense(
            worlds.HandCameraRequest(
                category, (float(estimate[0]), float(estimate[1]), float(estimate[2]))
            )
        )
    except ValueError as error:
        return SkillResult(False, f"fine approach impossible: {error}")
    ctx.trace.emit(
        "acquisition", ctx.world.time, sensor="hand_camera", percepts=len(seen)
    )
    anchor = call.anchors[symbol]
    fits: list[tuple[float, float, worlds.Percept]] = []
    away = math.inf
    for raw in seen:
        percept = convert(raw, pose, ctx.table.vectors)
        if not _fits(ctx, percept, symbol):
            continue
        d = math.hypot(raw.position[0] - estimate[0], raw.position[1] - estimate[1])
        if not near_anchor(anchor, percept):
            away = min(away, d)  # another object of its look, elsewhere
        else:
            fits.append((d, anchor_log_density(anchor, percept), raw))
    if not fits:
        elsewhere = ""
        if not math.isinf(away):
            elsewhere = f" where its anchor places it (the nearest that fits lies {away:.2f} m off)"
        return SkillResult(False, f"the hand camera does not see {symbol}{elsewhere}")
    # the neighbour of the right look closest to the head-camera estimate, if
    # the anchor's uncertainty tells it apart from every other one that fits
    fits.sort(key=lambda fit: fit[0])
    if any(not told_apart(fits[0][1], other) for _, other, _ in fits[1:]):
        spread = ", ".join(f"{d:.2f}" for d, _, _ in fits)
        return SkillResult(
            False,
            f"the hand camera sees {len(fits)} objects that fit {symbol} within "
            f"its anchor's uncertainty ({spread} m from the estimate): which one "
            "it is, is not known",
        )
    best, point = centred(
        ctx,
        category,
        fits[0][2],
        lambda raw: _fits(ctx, convert(raw, pose, ctx.table.vectors), symbol),
    )
    if not near_anchor(anchor, convert(best, pose, ctx.table.vectors)):
        # seen whole from above it, the object the first look showed at the
        # image's edge lies beyond the anchor's uncertainty: another object
        off = math.hypot(best.position[0] - estimate[0], best.position[1] - estimate[1])
        return SkillResult(
            False,
            f"the hand camera does not see {symbol} where its anchor places it "
            f"(the nearest that fits lies {off:.2f} m off, seen from above it)",
        )
    result = ctx.world.apply(worlds.Grasp(point))  # type: ignore[arg-type]
    if not result.success:
        return SkillResult(False, result.message or "the grasp failed")
    wrong = closed_on(best, result.observation)
    if wrong is not None:  # put it back where it was taken from
        ctx.world.apply(worlds.Place(point))  # type: ignore[arg-type]
        return SkillResult(False, f"closed on something else than {symbol}: {wrong}")
    ctx.held[symbol] = point  # type: ignore[assignment]
    return SkillResult(True, manipulated=(symbol,))


def _fits(ctx: SkillContext, percept: anchoring.Percept, symbol: str) -> bool:
    """Return True if a percept (believed world frame) matches ``symbol``'s description."""
    degree = anchoring.match(
        ctx.table.description(symbol), percept.attributes, ctx.table.grounding
    )
    return degree.possibility >= TRUTH_THRESHOLD


def release(ctx: SkillContext, call: SkillCall) -> SkillResult:
    """Put the held object down where it was picked up (robot frame)."""
    (symbol,) = call.args
    point = ctx.held.get(symbol)
    if point is None:
        return SkillResult(False, f"the robot is not holding {symbol}")
    result = ctx.world.apply(worlds.Place(point))
    if not result.success:
        return SkillResult(False, result.message or "the release failed")
    del ctx.held[symbol]
    return SkillResult(True, manipulated=(symbol,))


#: The default skills: action name -> skill.
SKILLS: dict[str, Skill] = {
    "gonear": Skill(gonear),
    "observe": Skill(observe, senses=frozenset({"label"})),
    "smell": Skill(smell, senses=frozenset({"odour"})),
    "grasp": Skill(grasp, holds=(0,), commits=True),
    "release": Skill(release, commits=True),
}


def default_skill_set(robot: worlds.RobotConfig | None = None) -> SkillSet:
    """Return the default skills (:data:`SKILLS`) as one run's skill set.

    Args:
        robot: The spec the world publishes of its robot; the default skills
            use none of it (a point out of reach is the world's refusal).
    """
    return SkillSet(SKILLS)
