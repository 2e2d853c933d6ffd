"""The oracle detector: regions from the renderer's object-id buffer.

It is the evaluator's detector and the ``--detector oracle`` ablation, never the
robot's default. Every region is exactly one object (pixel-exact); its class is
the true category and the label is readable when the object's true front face
is near enough and turned toward the camera. Attributes are still measured from
the region's colour and depth pixels, and the injected noise's variance is the
reported covariance. :mod:`worlds.detector_faults` corrupts its segmentation.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Sequence

import numpy as np

from worlds.camera import CameraConfig, Frame, Measured, Target, noisy_percepts
from worlds.geometry import Pose2D, focal_px, project
from worlds.noise import NOISE, NoiseModel, scaled_noise
from worlds.percepts import Percept, Technique, diagonal_cov
from worlds.regions import measure
from worlds.scene import surface_triangles


def region_stats(
    frame: Frame, lut: np.ndarray, count: int, config: CameraConfig
) -> dict:
    """Measure every region of the id buffer at once (:func:`worlds.regions.measure`).

    Args:
        frame: The rendered frame (with its id buffer).
        lut: Maps a segmentation value (body id) to a region index or -1.
        count: Number of regions.
        config: The camera that took the frame.

    Returns:
        The arrays of :func:`worlds.regions.measure`.
    """
    assert frame.seg is not None, "the oracle needs the id buffer"
    seg = frame.seg.ravel()
    body = np.where(seg >= 0, seg & 0xFFFFFF, lut.size - 1)
    return measure(frame, lut[np.minimum(body, lut.size - 1)], count, config)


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
    assert frame.seg is not None, "the oracle needs the id buffer"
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
    found: list[Measured] = []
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
        label = _label(target, frame, config, attributes["distance"], stats, i)
        if label is not None:
            attributes["label"] = label
        model = scaled_noise(
            noise or target.spec.noise or NOISE[target.spec.technique], noise_scale
        )
        box = tuple(int(v) for v in bbox[i])
        found.append(
            Measured(
                technique or target.spec.technique,
                attributes,
                centroids[i],
                box,  # type: ignore[arg-type]
                model,
                diagonal_cov(model.position_var),
            )
        )
    return noisy_percepts(
        found,
        rng,
        first_id=first_id,
        sensor=sensor,
        timestamp=timestamp,
        category=category,
    )


#: Half the label's width and height on a front face, as shares of the face's
#: half width and half height (:func:`worlds.scene.spawn` draws it so).
LABEL_AREA = (0.45, 0.3)


def _label(
    target: Target,
    frame: Frame,
    config: CameraConfig,
    distance: float,
    stats: dict[str, np.ndarray],
    i: int,
) -> float | None:
    """Return the label reader's flag for region ``i`` (1, 0), or None (unread).

    A label that shows is read; no label is said only where the whole of where
    a label stands is in the image.
    """
    if not target.spec.readable_front or not _label_readable(
        target, frame, distance, config
    ):
        return None
    label = bool(stats["white"][i] >= max(4.0, 0.01 * float(stats["pixels"][i])))
    if label or _label_area_in_view(target, frame, config):
        return float(label)
    return None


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


def _label_area_in_view(target: Target, frame: Frame, config: CameraConfig) -> bool:
    """Say whether where a label stands on the front face lies wholly in the image.

    The same rectangle on every readable front, labelled or not: a reader says
    nothing of a part of the face the image cut off.
    """
    hx, hy, hz = target.spec.half_extents
    normal = np.array([math.cos(target.yaw), math.sin(target.yaw), 0.0])
    face = target.position + hx * normal
    side = np.array([-normal[1], normal[0], 0.0]) * LABEL_AREA[0] * hy
    up = np.array([0.0, 0.0, LABEL_AREA[1] * hz])
    corners = np.array([face + a * side + b * up for a in (-1, 1) for b in (-1, 1)])
    height, width = frame.depth.shape
    uv, z = project(corners, frame.eye, frame.basis, config.fov_deg, width, height)
    return bool(
        np.all(z > 0.0)
        and np.all((uv[:, 0] >= 0.0) & (uv[:, 0] <= width))
        and np.all((uv[:, 1] >= 0.0) & (uv[:, 1] <= height))
    )
