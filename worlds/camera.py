"""The simulated camera: render with TinyRenderer, then measure regions from pixels.

The segmentation buffer is used only to say which pixels form one region; every
attribute on a percept is computed from the colour and depth pixels of that
region, and percepts get fresh ids in a shuffled order, so nothing on them
identifies a body.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from worlds.bullet import pybullet as p
from worlds.geometry import (
    Pose2D,
    focal_px,
    linear_depth,
    project,
    tan_half_fovs,
)
from worlds.noise import (
    NOISE,
    NoiseModel,
    perturb_attributes,
    perturb_position,
    scaled_noise,
)
from worlds.percepts import Percept, Technique, diagonal_cov
from worlds.scene import ObjectSpec, surface_triangles


@dataclass(frozen=True, slots=True)
class CameraConfig:
    """Image size, optics and detector behaviour of one camera.

    Attributes:
        width: Image width (px).
        height: Image height (px).
        fov_deg: Vertical field of view (degrees).
        near: Near clipping distance (m).
        far: Far clipping distance (m).
        miss_probability: Chance that a visible object yields no percept.
        failure_probability: Chance that a whole acquisition fails: the
            detector runs (it is counted) but returns nothing, as a stereo
            matcher or marker detector sometimes does; drawn from a generator of
            its own (seeded by the world's seed), so which acquisitions fail
            does not depend on the noise, and a zero rate draws nothing.
        min_pixels: Smallest region that counts as a detection.
        label_range: Labels are readable up to this distance (m).
        label_facing_deg: ...and when the label's face is turned at most this
            far from the camera.
        monocular: No depth: place each pixel where its ray meets the ground
            (z = 0), as a single downward camera must (WITAS); things above
            the ground are then placed, and sized, as if on it.
        top_surface: If set, positions come from each region's top face only
            (points within this many metres of its highest point), as the
            eye-in-hand camera's disparity-based fine approach does.

    Raises:
        ValueError: On non-positive sizes, ``near >= far``, or a probability
            outside [0, 1].
    """

    width: int = 320
    height: int = 240
    fov_deg: float = 60.0
    near: float = 0.05
    far: float = 20.0
    miss_probability: float = 0.0
    failure_probability: float = 0.0
    min_pixels: int = 12
    label_range: float = 1.5
    label_facing_deg: float = 50.0
    monocular: bool = False
    top_surface: float | None = None

    def __post_init__(self) -> None:
        if self.width < 8 or self.height < 8:
            raise ValueError(
                f"image must be at least 8×8, got {self.width}×{self.height}"
            )
        if not 0.0 < self.fov_deg < 180.0:
            raise ValueError(f"fov_deg must be in (0, 180), got {self.fov_deg}")
        if not 0.0 < self.near < self.far or not math.isfinite(self.far):
            raise ValueError(f"need 0 < near < far, got {self.near}, {self.far}")
        if not 0.0 <= self.miss_probability <= 1.0:
            raise ValueError(
                f"miss_probability must be in [0, 1]: {self.miss_probability}"
            )
        if not 0.0 <= self.failure_probability < 1.0:
            raise ValueError(
                f"failure_probability must be in [0, 1): {self.failure_probability}"
            )
        if self.min_pixels < 1:
            raise ValueError(f"min_pixels must be >= 1, got {self.min_pixels}")
        if self.top_surface is not None and not 0.0 < self.top_surface < math.inf:
            raise ValueError(f"top_surface must be > 0 m, got {self.top_surface}")
        if self.label_range < 0.0 or not 0.0 <= self.label_facing_deg <= 90.0:
            raise ValueError("label_range must be >= 0 and label_facing_deg in [0, 90]")


@dataclass(frozen=True, slots=True)
class Frame:
    """One rendered image with the camera pose it was taken from (world frame)."""

    rgb: np.ndarray
    depth: np.ndarray
    seg: np.ndarray
    eye: np.ndarray
    basis: np.ndarray


@dataclass(frozen=True, slots=True)
class Target:
    """An object the requested detector can fire on, as the renderer knows it."""

    spec: ObjectSpec
    bodies: tuple[int, ...]
    position: np.ndarray
    yaw: float


def render(
    client: int, eye: np.ndarray, basis: np.ndarray, config: CameraConfig
) -> Frame:
    """Render colour, linear depth and segmentation from a camera pose.

    Args:
        client: The pybullet client id.
        eye: Camera centre (world frame).
        basis: Rows forward, right, up (world frame).
        config: Image size and optics.

    Returns:
        The frame; ``depth`` is metric distance along the optical axis.
    """
    view = p.computeViewMatrix(
        eye.tolist(),
        (eye + basis[0]).tolist(),
        basis[2].tolist(),
        physicsClientId=client,
    )
    proj = p.computeProjectionMatrixFOV(
        config.fov_deg,
        config.width / config.height,
        config.near,
        config.far,
        physicsClientId=client,
    )
    _, _, rgba, depth, seg = p.getCameraImage(
        config.width,
        config.height,
        view,
        proj,
        renderer=p.ER_TINY_RENDERER,
        physicsClientId=client,
    )
    shape = (config.height, config.width)
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4)[..., :3]
    z = linear_depth(
        np.asarray(depth, dtype=np.float64).reshape(shape), config.near, config.far
    )
    return Frame(rgb, z, np.asarray(seg, dtype=np.int64).reshape(shape), eye, basis)


def region_stats(
    frame: Frame, lut: np.ndarray, count: int, config: CameraConfig
) -> dict:
    """Measure every region of the frame at once (no per-pixel Python loops).

    Args:
        frame: The rendered frame.
        lut: Maps a segmentation value (body id) to a region index or -1.
        count: Number of regions.
        config: The camera that took the frame.

    Returns:
        Arrays indexed by region: ``pixels``, ``rgb`` (mean), ``centroid``
        (world, m), ``depth`` (mean), ``bbox`` (u0, v0, u1, v1), ``moments``
        (xx, yy, xy of world x, y) and ``white`` (label-coloured pixel count).
    """
    h, w = frame.seg.shape
    seg = frame.seg.ravel()
    body = np.where(seg >= 0, seg & 0xFFFFFF, lut.size - 1)
    region = lut[np.minimum(body, lut.size - 1)]
    sel = np.flatnonzero(region >= 0)
    idx = region[sel]
    pixels = np.bincount(idx, minlength=count).astype(float)
    safe = np.maximum(pixels, 1.0)
    rgb = frame.rgb.reshape(-1, 3)[sel].astype(float)
    mean_rgb = (
        np.stack(
            [np.bincount(idx, rgb[:, k], minlength=count) for k in range(3)], axis=1
        )
        / safe[:, None]
    )
    # Back-project each pixel: P = eye + z (f + x_n tan(h/2) r + y_n tan(v/2) u).
    th, tv = tan_half_fovs(config.fov_deg, w, h)
    v_px, u_px = np.divmod(sel, w)
    xn = (2.0 * (u_px + 0.5) / w - 1.0) * th
    yn = (1.0 - 2.0 * (v_px + 0.5) / h) * tv
    f, r, up = frame.basis
    rays = f + xn[:, None] * r + yn[:, None] * up  # unit forward component
    if config.monocular:
        # Flat-ground assumption: eye_z + t ray_z = 0, t is also the axial depth.
        down = np.minimum(rays[:, 2], -1e-9)
        z = -frame.eye[2] / down
    else:
        z = frame.depth.ravel()[sel]
    pts = frame.eye + z[:, None] * rays
    if config.top_surface is not None:
        # Keep each region's top face only (within the tolerance of its highest
        # point): seen from above, its centroid is the axis of an upright object.
        top = np.full(count, -np.inf)
        np.maximum.at(top, idx, pts[:, 2])
        keep = pts[:, 2] >= top[idx] - config.top_surface
        c_idx, c_pts = idx[keep], pts[keep]
    else:
        c_idx, c_pts = idx, pts
    c_safe = np.maximum(np.bincount(c_idx, minlength=count), 1.0)
    centroid = (
        np.stack(
            [np.bincount(c_idx, c_pts[:, k], minlength=count) for k in range(3)],
            axis=1,
        )
        / c_safe[:, None]
    )  # c = Σ P / n
    dx = c_pts[:, 0] - centroid[c_idx, 0]
    dy = c_pts[:, 1] - centroid[c_idx, 1]
    moments = (
        np.stack(
            [
                np.bincount(c_idx, a, minlength=count)
                for a in (dx * dx, dy * dy, dx * dy)
            ],
            axis=1,
        )
        / c_safe[:, None]
    )  # second central moments of the measured surface in x, y
    mean_depth = np.bincount(idx, z, minlength=count) / safe
    # A region's rows and columns, via presence counts per (region, column).
    cols = np.bincount(idx * w + u_px, minlength=count * w).reshape(count, w) > 0
    rows = np.bincount(idx * h + v_px, minlength=count * h).reshape(count, h) > 0
    bbox = np.zeros((count, 4), dtype=int)
    bbox[:, 0] = cols.argmax(axis=1)
    bbox[:, 2] = w - 1 - cols[:, ::-1].argmax(axis=1)
    bbox[:, 1] = rows.argmax(axis=1)
    bbox[:, 3] = h - 1 - rows[:, ::-1].argmax(axis=1)
    hi, lo = rgb.max(axis=1), rgb.min(axis=1)
    is_white = (hi > 150.0) & (
        hi - lo < 0.2 * hi
    )  # bright and unsaturated (V > 0.6, S < 0.2)
    white = np.bincount(idx, is_white.astype(float), minlength=count)
    return {
        "pixels": pixels,
        "rgb": mean_rgb,
        "centroid": centroid,
        "depth": mean_depth,
        "bbox": bbox,
        "moments": moments,
        "white": white,
    }


def shape_class(width: float, height: float) -> str:
    """Classify a region coarsely by its measured aspect ratio.

    >>> shape_class(0.2, 0.5), shape_class(0.5, 0.1), shape_class(0.3, 0.3)
    ('tall', 'flat', 'compact')
    """
    ratio = height / max(width, 1e-9)
    if ratio > 1.5:
        return "tall"
    if ratio < 1.0 / 1.5:
        return "flat"
    return "compact"


def visible_fraction(pixels: float, area: float, config: CameraConfig) -> float:
    """Return the share of the silhouette that shows: visible pixels over its area.

    Parts hidden by other bodies or outside the image both count as not
    visible; with an unbounded silhouette the image size is the reference.

    >>> visible_fraction(50.0, 100.0, CameraConfig())
    0.5
    """
    reference = config.width * config.height if math.isinf(area) else max(area, 1.0)
    return float(min(1.0, pixels / reference))


def silhouette_areas(
    targets: Sequence[Target], frame: Frame, config: CameraConfig
) -> np.ndarray:
    """Return each object's unoccluded silhouette area in pixels (all at once).

    The projected faces of a closed convex surface cover its silhouette exactly
    twice (once by the faces toward the camera, once by those away), so the
    area is half the sum of the projected triangle areas. An object reaching
    behind the camera gets ``inf`` (its silhouette is unbounded).

    Args:
        targets: The objects.
        frame: The camera pose.
        config: The camera's optics.

    Returns:
        Areas (len(targets),) in square pixels.
    """
    tris = [surface_triangles(t.spec) for t in targets]
    owner = np.repeat(np.arange(len(targets)), [len(t) for t in tris])
    local = np.concatenate(tris)  # (T, 3, 3)
    yaw = np.array([t.yaw for t in targets])[owner]
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    world = np.empty_like(local)
    world[..., 0] = c * local[..., 0] - s * local[..., 1]  # R(yaw) p
    world[..., 1] = s * local[..., 0] + c * local[..., 1]
    world[..., 2] = local[..., 2]
    world += np.stack([t.position for t in targets])[owner][:, None, :]  # + t
    uv, z = project(
        world.reshape(-1, 3),
        frame.eye,
        frame.basis,
        config.fov_deg,
        config.width,
        config.height,
    )
    uv = uv.reshape(-1, 3, 2)
    e1, e2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    tri_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])  # ½|e1 × e2|
    area = 0.5 * np.bincount(owner, tri_area, minlength=len(targets))  # A = ½ Σ|Aᵢ|
    behind = (
        np.bincount(
            owner, (z.reshape(-1, 3) <= config.near).any(axis=1), minlength=len(targets)
        )
        > 0
    )
    return np.where(behind, np.inf, area)


def detect(
    frame: Frame,
    targets: Sequence[Target],
    robot: Pose2D,
    config: CameraConfig,
    rng: np.random.Generator,
    *,
    sensor: str,
    category: str,
    timestamp: float,
    first_id: int,
    noise: NoiseModel | None = None,
    technique: Technique | None = None,
    noise_scale: float = 1.0,
) -> list[Percept]:
    """Turn a frame into noisy percepts of the targets that are visible.

    Args:
        frame: The rendered frame.
        targets: Objects of the requested category.
        robot: The robot's true pose (the camera is calibrated to the base).
        config: The camera.
        rng: Source of noise, misses and the shuffle of percept order.
        sensor: Sensor name on the percepts.
        category: The requested detector.
        timestamp: World time.
        first_id: Id of the first percept of this cycle.
        noise: Noise for every detection (``None``: per technique or spec).
        technique: Technique for every detection (``None``: the spec's).
        noise_scale: Factor on every deviation of the noise (and the reported
            covariance), the robustness knob K.

    Returns:
        Percepts in random order with consecutive fresh ids.
    """
    if not targets:
        return []
    top = max(b for t in targets for b in t.bodies) + 2
    lut = np.full(max(top, int(frame.seg.max()) + 2), -1, dtype=np.int64)
    for i, target in enumerate(targets):
        lut[list(target.bodies)] = i
    stats = region_stats(frame, lut, len(targets), config)
    focal = focal_px(config.fov_deg, config.height)
    eye_robot = robot.to_frame(frame.eye[None, :])[0]
    # Per-region maths for all regions at once; the loop below only packs values.
    bbox = stats["bbox"]
    extent_px = (bbox[:, 2:] - bbox[:, :2] + 1).astype(float)
    metric = extent_px * stats["depth"][:, None] / focal  # length = pixels · z / f
    sxx, syy, sxy = stats["moments"].T
    yaw_world = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)  # principal axis of the surface
    yaw_robot = np.degrees(yaw_world - robot.yaw) % 180.0
    centroids = robot.to_frame(stats["centroid"])
    distances = np.linalg.norm(centroids - eye_robot, axis=1)
    areas = silhouette_areas(targets, frame, config)
    found: list[_Found] = []
    for i, target in enumerate(targets):
        n = float(stats["pixels"][i])
        if n < config.min_pixels or rng.random() < config.miss_probability:
            continue
        hue, sat, val = colorsys.rgb_to_hsv(*(stats["rgb"][i] / 255.0))
        width, height = float(metric[i, 0]), float(metric[i, 1])
        attributes = {
            "hue": hue * 360.0,
            "saturation": sat,
            "value": val,
            "width": width,
            "height": height,
            "size": max(width, height),
            "yaw": float(yaw_robot[i]),
            "visible_fraction": visible_fraction(n, float(areas[i]), config),
            "distance": float(distances[i]),
        }
        if target.spec.readable_front and _label_readable(
            target, frame, attributes["distance"], config
        ):
            attributes["label"] = float(stats["white"][i] >= max(4.0, 0.01 * n))
        model = scaled_noise(
            noise or target.spec.noise or NOISE[target.spec.technique], noise_scale
        )
        box = tuple(int(v) for v in bbox[i])
        found.append((target, attributes, centroids[i], box, model))
    return _noisy_percepts(
        found,
        rng,
        first_id=first_id,
        sensor=sensor,
        timestamp=timestamp,
        technique=technique,
        category=category,
    )


#: One measured region: its target, attributes, centroid, box and noise model.
_Found = tuple[Target, dict[str, float], np.ndarray, tuple, NoiseModel]


def _noisy_percepts(
    found: Sequence[_Found],
    rng: np.random.Generator,
    *,
    first_id: int,
    sensor: str,
    timestamp: float,
    technique: Technique | None,
    category: str,
) -> list[Percept]:
    """Return the measured regions as noisy percepts, in a random order."""
    order = rng.permutation(len(found))
    percepts = []
    for k, j in enumerate(order):
        target, attributes, centroid, box, model = found[j]
        noisy = perturb_attributes(attributes, model, rng)
        position = perturb_position(centroid, model, rng)
        percepts.append(
            Percept(
                percept_id=first_id + k,
                sensor=sensor,
                timestamp=timestamp,
                technique=technique or target.spec.technique,
                category=category,
                attributes=noisy,
                position=tuple(float(c) for c in position),
                position_cov=diagonal_cov(model.position_var),
                bbox=box,
                shape=shape_class(noisy["width"], noisy["height"]),
            )
        )
    return percepts


def _label_readable(
    target: Target, frame: Frame, distance: float, config: CameraConfig
) -> bool:
    """Say whether the front face is near enough and turned toward the camera."""
    if distance > config.label_range:
        return False
    normal = np.array([math.cos(target.yaw), math.sin(target.yaw)])
    to_eye = frame.eye[:2] - target.position[:2]
    cos_angle = normal @ to_eye / max(float(np.linalg.norm(to_eye)), 1e-9)
    return bool(cos_angle >= math.cos(math.radians(config.label_facing_deg)))
