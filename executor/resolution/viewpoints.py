"""Where else to stand to look at an object: viewpoints around it.

A label on a face turned away is read from another side; an object the image
did not show (a miss, something between the camera and it) may show from
another place. Both the plan's close look (``observe``) and the goal check
(:mod:`executor.verification.goal_check`) step around the object on the
bearings of :data:`VIEWPOINTS_DEG`, at the object's stand-off, facing it.
"""

from __future__ import annotations

import math

import worlds

#: Where else to stand: bearings (degrees) around the object, from the line of
#: sight the robot stood on; at the skill's stand-off distance, facing the
#: object. The camera reads a label turned at most 50 degrees away, so
#: 45-degree steps leave no side unseen.
VIEWPOINTS_DEG = (45.0, -45.0, 90.0, -90.0)


def bearing(target: tuple[float, float], pose: worlds.Pose2D) -> float:
    """Return the bearing (rad) from ``target`` to the robot at ``pose``.

    >>> round(bearing((1.0, 0.0), worlds.Pose2D(0.0, 0.0, 0.0)), 4)
    3.1416
    """
    return math.atan2(pose.y - target[1], pose.x - target[0])


def around(target: tuple[float, float], standoff: float, on: float) -> worlds.Pose2D:
    """Return the pose ``standoff`` from ``target`` on bearing ``on`` (rad), facing it.

    >>> p = around((1.0, 0.0), 0.5, math.pi / 2)
    >>> round(p.x, 4), round(p.y, 4), round(p.yaw, 4)
    (1.0, 0.5, -1.5708)
    """
    return worlds.Pose2D(
        target[0] + standoff * math.cos(on),
        target[1] + standoff * math.sin(on),
        math.remainder(on + math.pi, math.tau),  # facing the object
    )
