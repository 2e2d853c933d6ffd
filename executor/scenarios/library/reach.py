"""Where the base parks so the arm reaches what the hand must look at or grasp.

FRIEND's user parks the wheelchair at a station only roughly, so the far end of
a cart's row can lie beyond the arm's reach from where it stands. The world
publishes the arm's reach and the base's odometry error
(:class:`worlds.RobotConfig`); :func:`parking` uses them, not any truth, to say
how the base moves so that a robot-frame point lies within the reach: straight
toward the point, until it lies ``margin`` inside the reach, plus the move's own
drift (3σ of its odometry error, position and heading, at the point's distance).
The margin leaves room for the looks and the grasp that follow (the close looks'
estimate moves by centimetres from the overview's).
"""

from __future__ import annotations

import math

import worlds

__all__ = ["parking"]


def parking(
    point: tuple[float, float, float],
    reach: float,
    margin: float,
    motion: worlds.MotionNoise,
) -> worlds.Pose2D | None:
    """Return the base's move (robot frame) that brings ``point`` within reach.

    Args:
        point: A point the arm must reach (robot frame, m).
        reach: The arm's reach (m, horizontal distance from the base).
        margin: How far inside the reach (m) the point must lie after the move.
        motion: The base's odometry error, for the move's own drift.

    Returns:
        None if the point is within ``reach`` already, else the move: toward
        the point, heading unchanged, by as much as puts it ``margin`` plus the
        move's 3σ drift inside the reach.

    Raises:
        ValueError: If ``margin`` is not in [0, ``reach``).

    >>> noise = worlds.MotionNoise(0.0, 0.0, 0.0)
    >>> parking((1.0, 0.0, 0.8), 1.4, 0.05, noise) is None
    True
    >>> move = parking((0.0, 1.45, 0.8), 1.4, 0.05, noise)
    >>> [round(v, 3) + 0.0 for v in (move.x, move.y, move.yaw)]
    [0.0, 0.1, 0.0]
    """
    if not 0.0 <= margin < reach:
        raise ValueError(f"the margin must be in [0, reach), got {margin}")
    distance = math.hypot(point[0], point[1])
    if distance <= reach:
        return None
    step = distance - (reach - margin)
    # The move drifts by σ = k_t s in position and k_r s in heading (m/m, rad/m),
    # which shifts the point by s (k_t + k_r d) at distance d: 3σ of it more.
    drift = 3.0 * step * (motion.trans_sd_per_m + motion.rot_sd_per_m * distance)
    step = min(step + drift, distance)
    return worlds.Pose2D(step * point[0] / distance, step * point[1] / distance, 0.0)
