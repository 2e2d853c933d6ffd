"""Render a world to a PNG so a run can be looked at."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless; never opens a window
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402

from worlds.camera import CameraConfig  # noqa: E402
from worlds.camera import render as render_frame
from worlds.geometry import camera_basis  # noqa: E402
from worlds.world import BulletWorld  # noqa: E402

VIEWS = ("overview", "robot")


def render(
    world: BulletWorld,
    path: str | Path,
    *,
    view: str = "overview",
    width: int = 640,
    height: int = 480,
) -> Path:
    """Write an image of the world to ``path`` as PNG.

    Args:
        world: The world.
        path: Output file (parent directories must exist).
        view: ``overview`` (a fixed eye on the scene) or ``robot`` (the head camera).
        width: Image width (px).
        height: Image height (px).

    Returns:
        The path written.

    Raises:
        ValueError: For an unknown view or a size below 8 px.
    """
    if view not in VIEWS:
        raise ValueError(f"unknown view {view!r}; views: {', '.join(VIEWS)}")
    config = CameraConfig(width=width, height=height, far=200.0)
    if view == "robot":
        base = world.head_frame()
        eye, basis = base.eye, base.basis
    else:
        eye, target = world.overview_camera()
        d = target - eye
        yaw = float(np.arctan2(d[1], d[0]))
        pitch = float(np.arctan2(d[2], np.hypot(d[0], d[1])))
        basis = camera_basis(yaw, pitch)
    frame = render_frame(world.client, eye, basis, config)
    out = Path(path)
    mpimg.imsave(out, frame.rgb)
    return out
