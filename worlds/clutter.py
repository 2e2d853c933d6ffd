"""A table-top of many coloured objects in view: the perception benchmark's scene."""

from __future__ import annotations

import math

import numpy as np

from worlds.geometry import Pose2D
from worlds.layout import LaidOutWorld, Layout, Placed, Scenery
from worlds.percepts import Technique
from worlds.robot import RobotConfig
from worlds.scene import ObjectSpec


class ClutterWorld(LaidOutWorld):
    """``n`` boxes and cylinders of random colours spread in front of the robot.

    Args:
        n: Number of objects (>= 1).
        **kwargs: Passed to :class:`~worlds.world.BulletWorld`.

    Raises:
        ValueError: If ``n < 1``.
    """

    name = "clutter"
    #: A detector is trained for this world (worlds/detector_model.json).
    default_detector = "pixels"

    def __init__(self, *, n: int = 20, **kwargs) -> None:
        if n < 1:
            raise ValueError(f"clutter needs n >= 1 objects, got {n}")
        self.n = n
        super().__init__(**kwargs)

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return a robot whose camera looks down at the patch of objects."""
        return RobotConfig(camera_pitch_deg=-30.0)

    def layout(self, rng: np.random.Generator) -> Layout:
        """Return ``n`` objects on a grid with jitter, random sizes and colours."""
        cols = math.ceil(math.sqrt(self.n * 1.5))
        rows = math.ceil(self.n / cols)
        # A floor patch just larger than the objects' grid (a 0.15 m margin):
        # TinyRenderer's cost grows with the pixels it covers.
        half = (rows * 0.35 / 2.0 + 0.15, cols * 0.3 / 2.0 + 0.15, 0.01)
        centre = (1.6 + (rows - 1) * 0.35 / 2.0, 0.0, -0.01)
        floor = Scenery(half, centre, (0.55, 0.55, 0.5, 1.0))
        objects = []
        for i in range(self.n):
            row, col = divmod(i, cols)
            x = 1.6 + 0.35 * row + rng.uniform(-0.04, 0.04)
            y = (col - (cols - 1) / 2.0) * 0.3 + rng.uniform(-0.04, 0.04)
            shape = "box" if i % 2 == 0 else "cylinder"
            hx, hy, hz = (float(v) for v in rng.uniform(0.04, 0.09, 3))
            r, g, b = (float(c) for c in rng.uniform(0.05, 1.0, 3))
            spec = ObjectSpec(
                name=f"obj{i}",
                category="thing",
                shape=shape,
                half_extents=(hx, hy, hz),
                rgba=(r, g, b, 1.0),
                technique=Technique.COLOUR_SEGMENTATION,
                graspable=True,
            )
            yaw = float(rng.uniform(-math.pi, math.pi))
            objects.append(Placed(spec, float(x), float(y), yaw))
        # The benchmark's world model has no prior: it knows no object.
        return Layout(tuple(objects), (floor,), Pose2D(0.0, 0.0, 0.0), expected={})

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return an eye above and behind the robot, looking at the patch."""
        return np.array([-0.5, -1.5, 2.5]), np.array([2.2, 0.0, 0.0])
