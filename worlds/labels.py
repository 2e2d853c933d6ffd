"""Read a white label on a region from its pixels: the visible face, its area, contrast.

A label reader looks at the region's widest vertical face (its front, for a
suitcase) as the depth pixels show it: surface normals from the back-projected
points, the one or two faces most pixels of the region turn to (peaks of a
histogram of the normals' headings), and of those the widest in metres along
the face (a turned face shows fewer pixels but keeps its width). The label is
*readable* when that face
is within ``label_range`` of the camera, turned at most ``label_facing_deg``
from it (at a grazing angle the face shows too few pixels to read), and shows at
least :data:`MIN_FACE_PIXELS`. A readable face carries a label when enough of its
pixels are label-white (bright and unsaturated) and stand out from the rest of
the face by :data:`MIN_CONTRAST` in brightness. It carries none only where a
label's absence shows: the region in full view (one cut by the image border is
unreadable unless its label shows), a face of at least
:data:`MIN_ABSENT_FACE_PIXELS` turned at most :data:`MAX_ABSENT_FACING_DEG`
toward the camera; elsewhere a face without a label is not read. The reading
also gives the heading of the face read (:class:`LabelReading`): a box's back
looks like its front, and only the one who knows which side the label is on
can tell a front without a label from a back. Nothing here knows the object's
pose or which object it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from worlds.camera import CameraConfig, Frame
from worlds.segmentation import ray_grid

#: A face showing fewer pixels than this is not read.
MIN_FACE_PIXELS = 40
#: Brightness (max channel, [0, 1]) the label's pixels exceed the face's by.
MIN_CONTRAST = 0.3
#: A label shows at least this share of the region's pixels (and 4 pixels): a
#: label cut by the image border still counts when that much of it shows.
MIN_LABEL_SHARE = 0.003
#: A face without a label is read as having none only when it shows at least
#: this many pixels (a label covers about a seventh of a case's front: some
#: 140 pixels here, ten times the least a label is counted from) ...
MIN_ABSENT_FACE_PIXELS = 1000
#: ... and is turned at most this far (°) from the camera. At a steeper angle
#: the label's pixels thin out and a colour edge can cut the label off the
#: face's region: the labelled front then shows no label. Calibrated on
#: development runs (suitcase seeds 11400-11599, pixel detector): every face
#: read without a label that was the labelled front was turned 48° or more;
#: 153 of the 161 readings of a bare front were turned at most 35°, and all
#: showed 1 900 pixels or more.
MAX_ABSENT_FACING_DEG = 35.0
#: Vertical faces: normals at most this far from horizontal (|n_z| below it).
VERTICAL = 0.5


def _crop_normals(
    frame: Frame, box: tuple[int, int, int, int], config: CameraConfig
) -> tuple[np.ndarray, np.ndarray]:
    """Return points and unit normals (3×h×w each) of an image box, toward the eye."""
    u0, v0, u1, v1 = box
    xn, yn = ray_grid(frame.depth.shape[1], frame.depth.shape[0], config.fov_deg)
    xs, ys = slice(u0, u1 + 1), slice(v0, v1 + 1)
    z = frame.depth[ys, xs]
    f, r, up = frame.basis
    pts = np.stack(
        [
            frame.eye[k] + z * (f[k] + xn[ys, xs] * r[k] + yn[ys, xs] * up[k])
            for k in range(3)
        ]
    )  # P = eye + z (f + x_n r + y_n u)
    du = np.zeros_like(pts)
    dv = np.zeros_like(pts)
    du[:, :, 1:-1] = pts[:, :, 2:] - pts[:, :, :-2]
    dv[:, 1:-1] = pts[:, 2:] - pts[:, :-2]
    n = np.stack(
        [
            du[1] * dv[2] - du[2] * dv[1],
            du[2] * dv[0] - du[0] * dv[2],
            du[0] * dv[1] - du[1] * dv[0],
        ]
    )  # n = ∂P/∂u × ∂P/∂v
    norm = np.sqrt((n * n).sum(axis=0))
    toward = (n * (frame.eye[:, None, None] - pts)).sum(axis=0)
    n *= np.where(toward < 0.0, -1.0, 1.0) / np.maximum(norm, 1e-12)
    return pts, n


def _face_width(pts: np.ndarray, n: np.ndarray, face: np.ndarray) -> float:
    """Return a face's horizontal width (m): its points' spread along the face."""
    nx, ny = n[:2, face].mean(axis=1)
    along = pts[0, face] * -ny + pts[1, face] * nx  # the horizontal tangent
    return float(np.ptp(along)) if along.size else 0.0


@dataclass(frozen=True, slots=True)
class LabelReading:
    """What the reader made of a region's widest vertical face.

    Attributes:
        value: 1.0 (a label), 0.0 (no label on the face) or None (not read).
        face_yaw: Heading (degrees in [0, 360), counter-clockwise, in the
            frame's coordinates, those of its eye and basis) of the face's
            outward normal, or None when no face was found. A box's back is as
            wide as its front and looks the same: the heading says which of
            them was read.
        face_pixels: Pixels of the face.
        distance: Distance (m) from the eye to the face's centre.
        facing_deg: Angle between the face's normal and the ray to the eye.
    """

    value: float | None
    face_yaw: float | None = None
    face_pixels: int = 0
    distance: float = math.inf
    facing_deg: float = 90.0

    def __post_init__(self) -> None:
        if self.value not in (None, 0.0, 1.0):
            raise ValueError(f"a label reading is 1, 0 or None, got {self.value}")
        if self.face_pixels < 0 or not self.distance >= 0.0:
            raise ValueError("face pixels and distance must be >= 0")


#: The reading of a region that shows no vertical face.
NO_FACE = LabelReading(None)


def read_label(
    frame: Frame,
    mask: np.ndarray,
    box: tuple[int, int, int, int],
    config: CameraConfig,
) -> LabelReading:
    """Return the reading of the region's widest vertical face.

    Its value is 1.0 (a label), 0.0 (none) or None (the face is not readable);
    a face too small, too far or too turned is not read, and neither is a face
    without a label that the image border cuts, that shows fewer than
    :data:`MIN_ABSENT_FACE_PIXELS` or that is turned more than
    :data:`MAX_ABSENT_FACING_DEG` (a label's absence does not show there).

    Args:
        frame: The rendered frame (colour and depth).
        mask: The region's pixels within ``box`` (h×w, bool).
        box: The region's image box ``(u0, v0, u1, v1)``.
        config: The camera (``label_range``, ``label_facing_deg``).
    """
    if mask.shape[0] < 3 or mask.shape[1] < 3:
        return NO_FACE
    pts, n = _crop_normals(frame, box, config)
    inner = mask.copy()  # normals need both neighbours inside the region
    inner[:, 1:-1] &= mask[:, :-2] & mask[:, 2:]
    inner[1:-1] &= mask[:-2] & mask[2:]
    inner[:, [0, -1]] = False
    inner[[0, -1]] = False
    vertical = inner & (np.abs(n[2]) < VERTICAL)
    if vertical.sum() < MIN_FACE_PIXELS:
        return NO_FACE
    heading = np.arctan2(n[1][vertical], n[0][vertical])
    bins = np.floor((heading + math.pi) / (math.pi / 18.0)).astype(int) % 36
    counts = np.bincount(bins, minlength=36)
    smooth = counts + np.roll(counts, 1) + np.roll(counts, -1)
    faces = []
    for _ in range(2):  # the two most populated headings, 40°+ apart
        peak = int(np.argmax(smooth))
        if smooth[peak] < MIN_FACE_PIXELS:
            break
        face = np.zeros_like(vertical)
        face[vertical] = np.abs((bins - peak + 18) % 36 - 18) <= 1
        faces.append(face)
        smooth[np.abs((np.arange(36) - peak + 18) % 36 - 18) <= 3] = 0
    if not faces:
        return NO_FACE
    # The label face is the widest one, measured along the face in metres
    # (the foreshortening of a turned face does not shrink it).
    face = max(faces, key=lambda m: _face_width(pts, n, m))
    normal = n[:2, face].mean(axis=1)
    centre = pts[:, face].mean(axis=1)
    to_eye = frame.eye[:2] - centre[:2]
    cos_angle = float(normal @ to_eye) / max(
        float(np.linalg.norm(normal) * np.linalg.norm(to_eye)), 1e-9
    )
    face_yaw = math.degrees(math.atan2(float(normal[1]), float(normal[0]))) % 360.0
    pixels = int(face.sum())
    seen = LabelReading(
        None,
        face_yaw,
        pixels,
        float(np.linalg.norm(frame.eye - centre)),
        math.degrees(math.acos(max(-1.0, min(1.0, cos_angle)))),
    )
    if (
        pixels < MIN_FACE_PIXELS
        or seen.distance > config.label_range
        or seen.facing_deg > config.label_facing_deg
    ):
        return seen
    u0, v0, u1, v1 = box
    rgb = frame.rgb[v0 : v1 + 1, u0 : u1 + 1][face].astype(float) / 255.0
    hi, lo = rgb.max(axis=1), rgb.min(axis=1)
    white = (hi > 150.0 / 255.0) & (hi - lo < 0.2 * hi)  # V > 0.6, S < 0.2
    count = int(white.sum())
    if count < max(4.0, MIN_LABEL_SHARE * mask.sum()) or count == len(hi):
        # No label on the face: only a face in full view that shows enough
        # pixels says so (one cut by the image border may have it in the part
        # not seen; on one of few pixels a label shows too few to count).
        height, width = frame.depth.shape
        cut = u0 <= 0 or v0 <= 0 or u1 >= width - 1 or v1 >= height - 1
        if (
            cut
            or pixels < MIN_ABSENT_FACE_PIXELS
            or seen.facing_deg > MAX_ABSENT_FACING_DEG
        ):
            return seen
        return replace(seen, value=0.0)
    contrast = float(hi[white].mean() - hi[~white].mean())
    return replace(seen, value=1.0 if contrast >= MIN_CONTRAST else 0.0)
