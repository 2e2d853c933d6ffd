"""The last approach, measured: stand where the goal says, not where odometry does.

``gonear`` drives to a stand-off pose computed from one noisy detection, and the
base's odometry drifts on the way, so "near the case, facing it" is an *assumed*
effect: at three times the seeds' noise a run can read the right label and
still end 1.3 m away or 22 degrees off the case. Before a run reports success,
:func:`settle` measures that pose: it takes :data:`IMAGES` fresh images of the
last approach target, averages where they place it (so one image's error is
not followed), and, when the robot stands more than :data:`DISTANCE_M` off the
stand-off distance or :data:`BEARING_RAD` off facing it, drives to the stand-off
pose of that average (a short move, from close). Images and moves are
verification's, counted apart. With no measurement (the target not in view) the
pose stays assumed, as it was.
"""

from __future__ import annotations

import math

import numpy as np

from executor.core.outcome import GoalAtom
from executor.core.phases import PhasePort
from executor.knowledge import KnowledgeBase
from executor.resolution import ResolutionError
from executor.skills.binding import split_atom
from executor.skills.defaults import standoff_pose
from executor.verification.goal_check import goal_report

#: Fresh images averaged to measure the target's place.
IMAGES = 3
#: The robot re-approaches when its measured distance is this far (m) from the
#: stand-off distance...
DISTANCE_M = 0.15
#: ...or when the target's measured bearing is this far off its heading.
BEARING_RAD = math.radians(8.0)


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


def settle(port: PhasePort, goal: tuple[GoalAtom, ...]) -> None:
    """Measure the pose before the last approach target; re-approach if it is off.

    Only when an assumed goal atom is about that target (``near me right``) and
    the robot does not hold it.
    """
    symbol = last_approach(port)
    if symbol is None or symbol in port.state.held or "gonear" not in port.skills:
        return
    if not any(g.status == "assumed" and symbol in split_atom(g.atom)[1] for g in goal):
        return
    before = port.resolver.images
    try:
        place = _measure(port, symbol)
        if place is not None:
            _correct(port, symbol, place)
    finally:
        port.state.verification.spent(acquisitions=port.resolver.images - before)


def _measure(port: PhasePort, symbol: str) -> np.ndarray | None:
    """Return the mean (x, y) of ``symbol`` over fresh images, None if seen in < 2."""
    resolver = port.resolver
    category = resolver.category_of(symbol)
    seen = []
    for _ in range(IMAGES):
        resolver.acquire(category, fresh=True)
        try:
            percept = resolver.current_percept(symbol)
        except ResolutionError:
            percept = None
        position = None if percept is None else percept.position()
        if position is not None:
            seen.append(np.asarray(position[:2], dtype=float))
    port.trace.emit("verify", port.time, settle=symbol, images=IMAGES, seen=len(seen))
    return np.mean(seen, axis=0) if len(seen) >= 2 else None


def _correct(port: PhasePort, symbol: str, place: np.ndarray) -> None:
    """Drive to the stand-off pose of ``place`` if the robot is off it."""
    pose = port.pose()
    standoff = port.skill_config.standoff_for(port.table.types[symbol])
    dx, dy = float(place[0] - pose.x), float(place[1] - pose.y)
    off_distance = abs(math.hypot(dx, dy) - standoff)
    off_bearing = abs(math.remainder(math.atan2(dy, dx) - pose.yaw, math.tau))
    if off_distance <= DISTANCE_M and off_bearing <= BEARING_RAD:
        return
    goal = standoff_pose((pose.x, pose.y), (float(place[0]), float(place[1])), standoff)
    port.move(
        goal,
        settled=symbol,
        off_distance=round(off_distance, 3),
        off_bearing=round(off_bearing, 4),
    )


def settle_last_approach(port: PhasePort, knowledge: KnowledgeBase) -> None:
    """Settle the last approach against the goal as the run knows it (a final phase)."""
    settle(port, goal_report(port, knowledge))
