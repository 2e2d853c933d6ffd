"""The simulated camera: its configuration, rendering, and packing regions as percepts.

:func:`render` draws colour and depth with TinyRenderer, and the renderer's
object-id buffer only when asked (the evaluator and the oracle detector use it;
the pixel detector, :mod:`worlds.pixel_detector`, never does). Both detectors
hand their measured regions to :func:`noisy_percepts`, which draws the sensor
noise and gives fresh ids in a shuffled order, so nothing on a percept
identifies a body.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from worlds.bullet import pybullet as p
from worlds.geometry import (
    linear_depth,
)
from worlds.noise import (
    NoiseModel,
    perturb_attributes,
    perturb_position,
)
from worlds.percepts import Percept, Technique
from worlds.scene import ObjectSpec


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
    """One rendered image with the camera pose it was taken from (world frame).

    ``seg`` is the renderer's object-id buffer, for the evaluator and the
    oracle detector only; None when it was not rendered.
    """

    rgb: np.ndarray
    depth: np.ndarray
    seg: np.ndarray | None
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
    client: int,
    eye: np.ndarray,
    basis: np.ndarray,
    config: CameraConfig,
    *,
    segmentation: bool = True,
) -> Frame:
    """Render colour, linear depth and (if asked) the object-id buffer.

    Args:
        client: The pybullet client id.
        eye: Camera centre (world frame).
        basis: Rows forward, right, up (world frame).
        config: Image size and optics.
        segmentation: Render the object-id buffer (``Frame.seg``); without it
            pybullet skips the mask (``ER_NO_SEGMENTATION_MASK``).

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
        flags=0 if segmentation else p.ER_NO_SEGMENTATION_MASK,
        physicsClientId=client,
    )
    shape = (config.height, config.width)
    # A contiguous copy without the alpha channel: every detector reads the
    # colour planes, and strided reads of the fresh buffer cost more than this.
    rgb = cv2.cvtColor(
        np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4), cv2.COLOR_RGBA2RGB
    )
    z = linear_depth(
        np.asarray(depth, dtype=np.float64).reshape(shape), config.near, config.far
    )
    ids = np.asarray(seg, dtype=np.int64).reshape(shape) if segmentation else None
    return Frame(rgb, z, ids, eye, basis)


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


@dataclass(frozen=True, slots=True)
class Measured:
    """One region as a detector measured it, before the sensor noise is drawn.

    Attributes:
        technique: How it was detected.
        attributes: Measured values (hue, size, yaw, ...; see ``Percept``).
        position: Measured centroid (robot frame, m).
        bbox: Image box ``(u0, v0, u1, v1)``.
        noise: The sensor noise drawn on the attributes and the position.
        cov: The position covariance the percept reports (3×3, m²).
        yaw_var: The yaw variance the detector reports (deg²); None: the
            noise model's.
    """

    technique: Technique
    attributes: dict[str, float]
    position: np.ndarray
    bbox: tuple[int, int, int, int]
    noise: NoiseModel
    cov: tuple[tuple[float, ...], ...]
    yaw_var: float | None = None


def noisy_percepts(
    found: Sequence[Measured],
    rng: np.random.Generator,
    *,
    first_id: int,
    sensor: str,
    timestamp: float,
    category: str,
    order: np.ndarray | None = None,
) -> list[Percept]:
    """Return the measured regions as noisy percepts, in a random order.

    The order is one permutation draw (``order``: drawn by the caller, the
    percept ``k`` is region ``order[k]``), then each region draws its attribute
    noise and its position noise, in that order.
    """
    if order is None:
        order = rng.permutation(len(found))
    percepts = []
    for k, j in enumerate(order):
        region = found[j]
        noisy = perturb_attributes(region.attributes, region.noise, rng)
        position = perturb_position(region.position, region.noise, rng)
        percepts.append(
            Percept(
                percept_id=first_id + k,
                sensor=sensor,
                timestamp=timestamp,
                technique=region.technique,
                category=category,
                attributes=noisy,
                position=tuple(float(c) for c in position),
                position_cov=region.cov,
                bbox=region.bbox,
                shape=shape_class(noisy["width"], noisy["height"]),
            )
        )
    return percepts
