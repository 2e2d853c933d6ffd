"""The last approach, measured: stand where the goal says, not where odometry does.

``gonear`` drives to a stand-off pose computed from one noisy detection, and the
base's odometry drifts on the way, so "near the case, facing it" is an *assumed*
effect: at three times the seeds' noise a run can read the right label and
still end 1.3 m away or 22 degrees off the case. Before a run reports success,
:func:`settle` measures that pose: it takes :data:`IMAGES` fresh images of the
last approach target, averages where they place it (so one image's error is
not followed), and, when the robot stands more than :data:`DISTANCE_M` off the
stand-off distance or :data:`BEARING_RAD` off facing it, drives to the stand-off
pose of that average (a short move, from close). A place measured takes
:data:`MEASURED` images showing the target: when the first :data:`IMAGES` show
it fewer times, up to :data:`MORE_IMAGES` more are taken (a missed detection, a
failed acquisition); a target still shown once only is no measurement, and the
run does not claim to stand before it (:class:`GoalContradicted`, final).
When none of them shows the target, the robot turns toward where its anchor
places it and looks again; the target in none of those images either, the
run does not claim to stand before it (in mode ``none``, which matches no
image to an anchor, the pose stays assumed). The final check rests on the latest
images: after each re-approach the place is measured again from where the
robot stands then, and again corrected if off, up to :data:`APPROACHES`
re-approaches; still off by more than :data:`ACCEPT_DISTANCE_M` or
:data:`ACCEPT_BEARING_RAD` after the last, the run does not claim to stand
before it.
The distance counts with its uncertainty (:mod:`executor.verification.ranging`:
the range the camera measured, whatever the pose's own error, and its standard
deviation from the images' covariances): the robot stands before the target
only when the range plus :data:`~executor.verification.ranging.RANGE_Z` sigma
lies within :data:`ACCEPT_DISTANCE_M` beyond the stand-off. A range too
uncertain to decide is looked at again, :data:`RANGE_IMAGES` more images pooled
from where the robot stands; one off, or still undecided, is re-approached, and
still undecided after the last re-approach, the run does not claim to stand
before the target. A range that supports it makes the approach's goal atoms
(``near c``) *sensed*, measured at the end.
Sightings that scatter beyond their own covariances (a χ² test of their planar
scatter, :data:`AGREEMENT`) measure no place either: at heavy noise a look-alike
beside the target can take its place in an image, and the average of two cases'
sightings is a place before neither; the robot does not drive there, and the
pose stays assumed (the disagreement is traced). Images
and moves are verification's, counted apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

import anchoring
import worlds
from executor.core.outcome import GoalAtom, GoalContradicted
from executor.core.phases import PhasePort
from executor.knowledge import KnowledgeBase
from executor.resolution import ResolutionError
from executor.skills.binding import split_atom
from executor.skills.defaults import standoff_pose
from executor.skills.label_face import face_unread
from executor.verification.goal_check import goal_report
from executor.verification.ranging import Range, measured_range

#: Fresh images averaged to measure the target's place.
IMAGES = 3
#: Images showing the target that measure its place.
MEASURED = 2
#: Fresh images taken beyond :data:`IMAGES` while fewer than :data:`MEASURED` show it.
MORE_IMAGES = 3
#: The robot re-approaches when its measured distance is this far (m) from the
#: stand-off distance...
DISTANCE_M = 0.15
#: ...or when the target's measured bearing is this far off its heading.
BEARING_RAD = math.radians(8.0)
#: Re-approaches at most; each is followed by a new measurement.
APPROACHES = 2
#: After the last re-approach, the robot stands before the target when its
#: measured distance is within this (m) of the stand-off distance...
ACCEPT_DISTANCE_M = 2.0 * DISTANCE_M
#: ...and its measured bearing within this of the heading.
ACCEPT_BEARING_RAD = 2.0 * BEARING_RAD
#: Fresh images taken more, from where the robot stands, when the range of the
#: first ones cannot decide whether it stands within :data:`ACCEPT_DISTANCE_M`
#: of the stand-off distance (:class:`~executor.verification.ranging.Range`).
RANGE_IMAGES = 6
#: Sightings whose planar scatter about their weighted mean exceeds this
#: quantile of χ² (2 per sighting beyond the first) disagree with their own
#: covariances: they are not one measured place.
AGREEMENT = 0.99


def last_approach(port: PhasePort) -> str | None:
    """Return the symbol the last successful ``gonear`` step went to, or None."""
    for record in reversed(port.trace.of_kind("skill")):
        name, args = split_atom(record["action"])
        binding = port.binding(name)
        if binding.skill != "gonear":
            continue
        if not record["success"]:
            return None
        (symbol,) = binding.skill_args(args)
        return symbol
    return None


def settle(port: PhasePort, goal: tuple[GoalAtom, ...]) -> Settled:
    """Measure the pose before the last approach target; re-approach if it is off.

    Only when an assumed goal atom is about that target (``near me right``) and
    the robot does not hold it.

    Returns:
        The target's percepts in the latest fresh images (from where the robot
        stands at the end), and whether their range supports standing before it.

    Raises:
        GoalContradicted: If the latest images do not show the robot before
            the target (``final``): it was seen in one fresh image only, in
            none (nor after turning toward it), or still off, or its range
            still undecided, after :data:`APPROACHES` re-approaches.
    """
    symbol = last_approach(port)
    if symbol is None or symbol in port.state.held or "gonear" not in port.skills:
        return Settled((), False)
    if not any(g.status == "assumed" and symbol in split_atom(g.atom)[1] for g in goal):
        return Settled((), False)
    before = port.resolver.images
    try:
        return _settle(port, symbol)
    finally:
        port.state.verification.spent(acquisitions=port.resolver.images - before)


def _settle(port: PhasePort, symbol: str) -> Settled:
    """Run :func:`settle`'s measure-and-correct loop on ``symbol``."""
    standoff = port.skill_config.standoff_for(port.table.types[symbol])
    percepts = _measure_seen(port, symbol)
    approaches = 0
    looked_again = False
    while percepts:  # none in mode none: nothing measured, the pose stays assumed
        seen = [q for q in (p.position() for p in percepts) if q is not None]
        place = np.mean([np.asarray(q[:2], dtype=float) for q in seen], axis=0)
        if not _agree(port, symbol, percepts):
            break
        off_distance, off_bearing = _off(port, symbol, place)
        distance = _range(port, percepts)
        sure = distance is None or distance.supports(standoff, ACCEPT_DISTANCE_M)
        if off_distance <= DISTANCE_M and off_bearing <= BEARING_RAD and sure:
            return Settled(tuple(percepts), distance is not None)
        last = approaches == APPROACHES
        accepted = (
            off_distance <= ACCEPT_DISTANCE_M and off_bearing <= ACCEPT_BEARING_RAD
        )
        if last and accepted and sure:
            return Settled(tuple(percepts), distance is not None)
        if (
            distance is not None
            and not sure
            and not looked_again
            and not distance.denies(standoff, ACCEPT_DISTANCE_M)
        ):
            # too uncertain to decide: more images from here narrow the range
            looked_again = True
            _trace_range(port, symbol, distance, standoff)
            percepts = percepts + _look_again(port, symbol)
            continue
        if last:
            if distance is not None and accepted:
                raise GoalContradicted(
                    f"the robot's distance to {symbol} is not measured within the "
                    f"stand-off's tolerance: after {APPROACHES} re-approaches its "
                    f"last images place {symbol} {distance.metres:.2f} m away "
                    f"(sigma {distance.sigma:.2f} m), the stand-off {standoff:.2f} m "
                    f"plus {ACCEPT_DISTANCE_M:.2f} m",
                    final=True,
                )
            raise GoalContradicted(
                f"the robot does not stand before {symbol}: after {APPROACHES} "
                f"re-approaches its last images place {symbol} "
                f"{off_distance:.2f} m off the stand-off distance and "
                f"{math.degrees(off_bearing):.0f} degrees off the heading",
                final=True,
            )
        _correct(port, symbol, place, off_distance, off_bearing)
        approaches += 1
        looked_again = False
        percepts = _measure_seen(port, symbol)
    return Settled(tuple(percepts), False)


@dataclass(frozen=True, slots=True)
class Settled:
    """What :func:`settle` measured before the last approach target.

    Attributes:
        percepts: The target's percepts in the latest fresh images.
        near: Whether their range supports the robot standing before it (a
            measured range within the stand-off's tolerance, with its
            uncertainty); False when nothing was measured.
    """

    percepts: tuple[anchoring.Percept, ...]
    near: bool


def _range(port: PhasePort, percepts: list[anchoring.Percept]) -> Range | None:
    """Return the measured range to the sightings (None: one has no covariance)."""
    planar = _planar(port, percepts)
    if planar is None:
        return None
    pose = port.pose()
    return measured_range(*planar, (pose.x, pose.y))


def _planar(
    port: PhasePort, percepts: list[anchoring.Percept]
) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the sightings' planar points and covariances (None: one has none)."""
    params = port.resolver.manager.find_params
    points, covs = [], []
    for p in percepts:
        q, cov = p.position(params.position), p.covariances.get(params.position)
        if q is None or cov is None:
            return None
        points.append(np.asarray(q[:2], dtype=float))
        covs.append(np.asarray(cov, dtype=float)[:2, :2])
    return np.array(points), np.array(covs)


def _trace_range(
    port: PhasePort, symbol: str, distance: Range, standoff: float
) -> None:
    """Trace a range too uncertain to decide whether the robot stands before ``symbol``."""
    port.trace.emit(
        "verify",
        port.time,
        undecided=symbol,
        range=round(distance.metres, 3),
        sigma=round(distance.sigma, 3),
        limit=round(standoff + ACCEPT_DISTANCE_M, 3),
    )


def _measure_seen(port: PhasePort, symbol: str) -> list[anchoring.Percept]:
    """Return the percepts of ``symbol`` in fresh images that show it.

    When none of them shows it, the robot turns toward where the symbol's
    anchor places it and looks again. Not in mode ``none``: it keeps no anchor
    from one image to the next (each use detects afresh), so its images are
    not matched to the target here, and the pose stays assumed.

    Raises:
        GoalContradicted: As :func:`_measure`, or if no image shows the target,
            after the turn either (``final``).
    """
    percepts = _measure(port, symbol)
    if percepts or port.resolver.mode == "none":
        return percepts
    anchor = port.resolver.manager.anchors.get(symbol)
    where = None if anchor is None else anchor.position
    if where is not None:
        pose = port.pose()
        yaw = math.atan2(float(where[1]) - pose.y, float(where[0]) - pose.x)
        if abs(math.remainder(yaw - pose.yaw, math.tau)) > 1e-3:
            port.move(worlds.Pose2D(pose.x, pose.y, yaw), turned=symbol)
        percepts = _measure(port, symbol)
    if not percepts:
        raise GoalContradicted(
            f"the robot's place before {symbol} is not measured: {symbol} was in "
            "none of the fresh images from there, nor after turning toward where "
            "its anchor places it",
            final=True,
        )
    return percepts


def _measure(port: PhasePort, symbol: str) -> list[anchoring.Percept]:
    """Return the percepts of ``symbol`` in fresh images.

    :data:`IMAGES` of them, and up to :data:`MORE_IMAGES` more while fewer than
    :data:`MEASURED` show the target, once one has.

    Raises:
        GoalContradicted: If the target was shown, but in one image only
            (``final``): where the robot stands before it is not measured.
    """
    seen: list[anchoring.Percept] = []
    images = 0
    while images < IMAGES or (
        0 < len(seen) < MEASURED and images < IMAGES + MORE_IMAGES
    ):
        images += 1
        seen.extend(_sight(port, symbol))
    port.trace.emit("verify", port.time, settle=symbol, images=images, seen=len(seen))
    if 0 < len(seen) < MEASURED:
        raise GoalContradicted(
            f"the robot's place before {symbol} is not measured: {symbol} was seen "
            f"in {len(seen)} of {images} fresh images from there",
            final=True,
        )
    return seen


def _look_again(port: PhasePort, symbol: str) -> list[anchoring.Percept]:
    """Return the percepts of ``symbol`` in :data:`RANGE_IMAGES` more fresh images."""
    seen = [p for _ in range(RANGE_IMAGES) for p in _sight(port, symbol)]
    port.trace.emit(
        "verify", port.time, settle=symbol, images=RANGE_IMAGES, seen=len(seen)
    )
    return seen


def _sight(port: PhasePort, symbol: str) -> list[anchoring.Percept]:
    """Return the percept of ``symbol`` in one fresh image (none if not seen)."""
    resolver = port.resolver
    resolver.acquire(resolver.category_of(symbol), fresh=True)
    try:
        percept = resolver.current_percept(symbol)
    except ResolutionError:
        return []
    return [percept] if percept is not None and percept.position() is not None else []


def scatter(points: np.ndarray, covs: np.ndarray) -> float:
    """Return the χ² statistic of points about their information-weighted mean.

    ``Σᵢ (xᵢ − m)ᵀ Σᵢ⁻¹ (xᵢ − m)`` with ``m = (Σᵢ Σᵢ⁻¹)⁻¹ Σᵢ Σᵢ⁻¹ xᵢ``: for n
    measurements of one point with these covariances it is χ² with d(n − 1)
    degrees of freedom (d the points' dimension).

    >>> eye = np.stack([np.eye(2)] * 2)
    >>> scatter(np.array([[0.0, 0.0], [2.0, 0.0]]), eye)
    2.0
    """
    info = np.linalg.inv(covs)
    mean = np.linalg.solve(info.sum(axis=0), np.einsum("nij,nj->i", info, points))
    e = points - mean
    return float(np.einsum("ni,nij,nj->", e, info, e))


def _agree(port: PhasePort, symbol: str, percepts: list[anchoring.Percept]) -> bool:
    """Return whether the sightings of ``symbol`` agree with their covariances.

    Under heavy noise a look-alike beside the target can take its place in an
    image (its percept is the one the anchor took); the sightings then scatter
    far beyond what their covariances allow, and their mean is a place between
    two objects. They agree when their planar scatter (:func:`scatter`) is
    within the :data:`AGREEMENT` quantile of χ²; a disagreement is traced
    (``verify``: ``disagree``, the statistic and its bound). Sightings without
    a covariance are not tested (they agree).
    """
    planar = _planar(port, percepts)
    if planar is None:
        return True
    points, covs = planar
    dof = 2 * (len(points) - 1)
    value = scatter(points, covs)
    bound = float(chi2.ppf(AGREEMENT, dof))
    agree = value <= bound
    if not agree:
        port.trace.emit(
            "verify",
            port.time,
            disagree=symbol,
            chi2=round(value, 2),
            bound=round(bound, 2),
        )
    return agree


def _off(port: PhasePort, symbol: str, place: np.ndarray) -> tuple[float, float]:
    """Return how far the robot is off the stand-off distance (m) and facing ``place``."""
    pose = port.pose()
    standoff = port.skill_config.standoff_for(port.table.types[symbol])
    dx, dy = float(place[0] - pose.x), float(place[1] - pose.y)
    off_distance = abs(math.hypot(dx, dy) - standoff)
    off_bearing = abs(math.remainder(math.atan2(dy, dx) - pose.yaw, math.tau))
    return off_distance, off_bearing


def _correct(
    port: PhasePort,
    symbol: str,
    place: np.ndarray,
    off_distance: float,
    off_bearing: float,
) -> None:
    """Drive to the stand-off pose of ``place`` (the robot is off it by these)."""
    pose = port.pose()
    standoff = port.skill_config.standoff_for(port.table.types[symbol])
    goal = standoff_pose((pose.x, pose.y), (float(place[0]), float(place[1])), standoff)
    port.move(
        goal,
        settled=symbol,
        off_distance=round(off_distance, 3),
        off_bearing=round(off_bearing, 4),
    )


def settle_last_approach(port: PhasePort, knowledge: KnowledgeBase) -> None:
    """Settle the last approach against the goal as the run knows it (a final phase).

    Raises:
        GoalContradicted: If the fresh images contradict a goal atom sensed of
            the target (:func:`contradicted`): the atom is unknown again and the
            run plans again to sense it; or as :func:`settle` (``final``).
    """
    measured = port.state.verification.measured
    measured.clear()  # a range measured before this run's last moves says nothing
    goal = goal_report(port, knowledge)
    settled = settle(port, goal)
    percepts = list(settled.percepts)
    if settled.near:
        measured.update(approached(port, knowledge, goal))
    for atom in contradicted(port, goal, percepts):
        knowledge.forget(atom)
        port.state.observations.pop(atom, None)
        port.state.verification.checked.discard(atom)
        port.state.verification.recheck()
        port.trace.emit("recheck", port.time, atom=atom, why="the last images deny it")
        raise GoalContradicted(
            f"the last images of its object contradict the goal atom {atom}, sensed "
            "before: it is sensed again",
            final=False,
        )


def approached(
    port: PhasePort, knowledge: KnowledgeBase, goal: tuple[GoalAtom, ...]
) -> set[str]:
    """Return the assumed goal atoms the last approach made true (``near c``).

    What the range measured from the last images decides: the atoms about the
    last approach target that its ``gonear`` step's action adds.
    """
    for record in reversed(port.trace.of_kind("skill")):
        name, args = split_atom(record["action"])
        if port.binding(name).skill != "gonear":
            continue
        adds = knowledge.adds(record["action"])
        return {g.atom for g in goal if g.status == "assumed" and g.atom in adds}
    return set()


def contradicted(
    port: PhasePort, goal: tuple[GoalAtom, ...], percepts: list[anchoring.Percept]
) -> list[str]:
    """Return the goal atoms sensed of the last approach target its last images deny.

    The latest evidence counts: a predicate the head camera measured on the
    target in the images of :func:`settle` (``percepts``: a label read from
    close by) whose degree, in most of them, says the opposite of what was
    sensed before.
    """
    symbol = last_approach(port)
    if symbol is None:
        return []
    kind = port.table.types.get(symbol)
    out = []
    for g in goal:
        predicate, args = split_atom(g.atom)
        if g.status != "sensed" or args != (symbol,) or g.holds is None or kind is None:
            continue
        grounding = port.table.grounding.lookup(predicate, kind)
        side = port.skill_config.label_side_of(kind)
        degrees = [
            degree
            for p in percepts
            if grounding.attribute in p.attributes
            for degree in (grounding.degree(p.attributes[grounding.attribute]),)
            # no label on a face not the label's denies nothing
            if degree >= 0.5
            or grounding.attribute != "label"
            or face_unread(p, side) is None
        ]
        denied = [d for d in degrees if (d >= 0.5) != g.holds]
        if degrees and 2 * len(denied) > len(degrees):
            out.append(g.atom)
    return out
