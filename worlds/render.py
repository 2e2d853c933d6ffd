"""Render a world to a PNG so a run can be looked at."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from worlds.camera import CameraConfig
from worlds.camera import render as render_frame
from worlds.geometry import camera_basis
from worlds.world import BulletWorld

VIEWS = ("overview", "robot")


def encode_png(rgb: np.ndarray) -> bytes:
    r"""Encode an 8-bit RGB image (H×W×3) as PNG bytes.

    Written out here (a few lines of zlib) so that importing ``worlds`` does not
    pull in matplotlib or pick a plotting backend for the caller.

    Raises:
        ValueError: If the array is not H×W×3 of uint8.

    >>> png = encode_png(np.zeros((2, 3, 3), dtype=np.uint8))
    >>> png[:8] == b"\x89PNG\r\n\x1a\n", struct.unpack(">II", png[16:24])
    (True, (3, 2))
    """
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"need an H×W×3 uint8 image, got {rgb.shape} {rgb.dtype}")
    height, width = rgb.shape[:2]

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    # Each row starts with filter type 0 (none).
    rows = np.concatenate([np.zeros((height, 1), np.uint8), rgb.reshape(height, -1)], 1)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit RGB
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + chunk(b"IEND", b"")
    )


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
    out.write_bytes(encode_png(np.ascontiguousarray(frame.rgb)))
    return out
