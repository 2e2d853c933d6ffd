"""The pixel detector: percepts from the rendered colour and depth pixels only.

One image goes through four steps, none of which reads the renderer's id buffer
or anything about a body:

1. **segmentation** (:mod:`worlds.segmentation`): regions from depth
   discontinuities, concave creases and colour edges;
2. **measurement** (:func:`worlds.regions.measure`): each region's colour,
   metric extents, centroid, heights, label-white pixels;
3. **classification** (:mod:`worlds.classifier`): the world's learned
   classifier names each region's class (or ``none``, scenery); the requested
   detector returns the regions of its class;
4. **labels and uncertainty**: the label reader (:mod:`worlds.labels`) on the
   classes that carry labels, and the calibrated position correction and
   covariance (:mod:`worlds.calibration`) by class and measured distance.

The sensor's noise (the technique's :class:`~worlds.noise.NoiseModel`, scaled
by the noise knob) is drawn on the measured values as for the oracle; the
calibration was measured with it, so the covariance covers both. The miss and
false-positive knobs apply on top: a region is dropped with the miss
probability, and spurious regions are painted on scenery with the class's
training colour and size.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from worlds.calibration import (
    Calibration,
    ClassCalibration,
    aspect_of,
    ray_axes_many,
    touches_border,
)
from worlds.camera import CameraConfig, Frame, Measured, noisy_percepts
from worlds.classifier import NONE, RegionClassifier, region_features
from worlds.faults import Faults
from worlds.geometry import Pose2D, focal_px
from worlds.labels import read_label
from worlds.noise import NoiseModel, scaled_noise
from worlds.percepts import Percept, Technique
from worlds.pixel_faults import corrupt_regions
from worlds.regions import measure, summarise
from worlds.segmentation import SegmenterConfig, outline_pairs, segment


@dataclass(frozen=True, slots=True)
class ClassSensor:
    """How the head camera detects one class: its technique and its noise."""

    technique: Technique
    noise: NoiseModel


@dataclass(frozen=True, slots=True, eq=False)
class PixelDetector:
    """The configuration of one world's pixel detector.

    Attributes:
        world: The world's name (keys the calibration table).
        classifier: The world's region classifier.
        calibration: The calibration table.
        sensors: Class -> its technique and noise.
        label_classes: Classes whose regions the label reader inspects.
        segmenter: The segmenter's thresholds.
    """

    world: str
    classifier: RegionClassifier
    calibration: Calibration
    sensors: Mapping[str, ClassSensor]
    label_classes: frozenset[str] = frozenset()
    segmenter: SegmenterConfig = field(default_factory=SegmenterConfig)

    @property
    def categories(self) -> tuple[str, ...]:
        """Return the classes it detects (its classifier's, scenery aside)."""
        return tuple(sorted(c for c in self.classifier.classes if c != NONE))

    def errors(
        self, sensor: str, category: str, *, cut: bool = False
    ) -> ClassCalibration:
        """Return the calibrated error of a class seen by a sensor (cut regions)."""
        return self.calibration.lookup(self.world, sensor, category, cut=cut)


@dataclass(frozen=True, slots=True, eq=False)
class Regions:
    """The regions of one image, summarised and classified.

    Attributes:
        labels: Region index per pixel (H×W), -1 for none.
        depth: Axial depth per pixel the regions were cut by (m).
        stats: The summary of :func:`worlds.regions.summarise`.
        features: The classifier's features (regions × features).
        classes: Each region's class.
    """

    labels: np.ndarray
    depth: np.ndarray
    stats: dict[str, np.ndarray]
    features: np.ndarray
    classes: list[str]


def segment_regions(
    frame: Frame, config: CameraConfig, segmenter: SegmenterConfig
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """Segment and summarise one image: labels, depth, summary, features.

    The classifier's training views go through this very function
    (:mod:`worlds.detector_training`), so it sees the features it was trained on.
    """
    seg = segment(
        frame.rgb,
        frame.depth,
        frame.eye,
        frame.basis,
        config.fov_deg,
        config.far,
        monocular=config.monocular,
        config=replace(segmenter, min_pixels=config.min_pixels),
    )
    stats = summarise(seg, frame.rgb)
    features = region_features(stats, frame.basis, config.fov_deg, seg.labels.shape)
    return seg.labels, seg.depth, stats, features


def find_regions(
    frame: Frame, config: CameraConfig, detector: PixelDetector
) -> Regions:
    """Segment, summarise and classify one image (colour and depth only)."""
    labels, depth, stats, features = segment_regions(frame, config, detector.segmenter)
    classes = detector.classifier.predict(features)
    return Regions(labels, depth, stats, features, classes)


def visible_outlines(
    labels: np.ndarray, z: np.ndarray, indices: list[int]
) -> np.ndarray:
    """Return each listed region's share of outline pixels nothing nearer hides.

    An outline pixel is hidden when its outside neighbour is beyond the image
    border or a pixel of another region more than 3% nearer. Only the outline's
    pixel pairs (:func:`worlds.segmentation.outline_pairs`) and the border are
    read.
    """
    n = len(indices)
    lut = np.full(int(labels.max()) + 2, -1, dtype=np.int64)
    lut[np.asarray(indices, dtype=np.int64) + 1] = np.arange(n)
    flat, zf = labels.reshape(-1), z.reshape(-1)
    outline = np.zeros(n)
    hidden = np.zeros(n)
    for at, other in outline_pairs(labels):
        la, lb, za, zb = flat[at], flat[other], zf[at], zf[other]
        for own, nb, z_own, z_nb in ((la, lb, za, zb), (lb, la, zb, za)):
            mine = lut[own + 1]
            inside = mine >= 0
            mine = mine[inside]
            occluded = (nb[inside] >= 0) & (z_nb[inside] < 0.97 * z_own[inside])
            outline += np.bincount(mine, minlength=n)
            hidden += np.bincount(mine[occluded], minlength=n)
    for border in (labels[0], labels[-1], labels[:, 0], labels[:, -1]):
        mine = lut[border + 1]
        beyond = np.bincount(mine[mine >= 0], minlength=n)  # a side off the image
        outline += beyond
        hidden += beyond
    return 1.0 - hidden / np.maximum(outline, 1.0)


def detect(
    frame: Frame,
    robot: Pose2D,
    config: CameraConfig,
    detector: PixelDetector,
    rng: np.random.Generator,
    *,
    sensor: str,
    category: str,
    timestamp: float,
    first_id: int,
    noise: NoiseModel | None = None,
    technique: Technique | None = None,
    noise_scale: float = 1.0,
    spurious: int = 0,
    fault_rng: np.random.Generator | None = None,
    faults: Faults | None = None,
) -> tuple[list[Percept], Frame, dict[int, float]]:
    """Turn one image into percepts of the requested class.

    Args:
        frame: The rendered frame (colour and depth; ``seg`` is not read).
        robot: The robot's pose the camera is calibrated to.
        config: The camera.
        detector: The world's pixel detector.
        rng: Source of misses, sensor noise and the shuffle of percept order.
        sensor: Sensor name on the percepts (keys the calibration too).
        category: The requested detector.
        timestamp: World time.
        first_id: Id of the first percept of this cycle.
        noise: Noise for every detection (``None``: the class's).
        technique: Technique for every detection (``None``: the class's).
        noise_scale: The noise knob K (the sensor noise's deviations × K).
        spurious: Spurious regions to paint on scenery (the false-positive knob).
        fault_rng: The faults' generator (where spurious regions go, which
            regions the segmentation faults hit).
        faults: The segmentation fault knobs (confusion, merge, split;
            :mod:`worlds.pixel_faults`), or None.

    Returns:
        The percepts in random order with consecutive fresh ids, the frame as
        measured (with any spurious regions painted in), and each percept's
        calibrated yaw variance (deg², by percept id).
    """
    if category not in detector.categories:
        raise ValueError(
            f"the pixel detector of {detector.world} has no class {category!r}; "
            f"known: {list(detector.categories)}"
        )
    frame = replace(frame, seg=None)
    regions = find_regions(frame, config, detector)
    if faults is not None and faults.corrupts_segmentation and fault_rng is not None:
        labels, classes = corrupt_regions(
            regions.labels, regions.classes, regions.stats, category, faults, fault_rng
        )
        regions = replace(regions, labels=labels, classes=classes)
    chosen = [i for i, c in enumerate(regions.classes) if c == category]
    painted: list[int] = []
    if spurious and fault_rng is not None:
        frame, regions, painted = _paint_spurious(
            frame, regions, config, detector, category, spurious, fault_rng
        )
    found = [
        m
        for _, m in measure_class(
            frame,
            regions,
            [*chosen, *painted],
            robot,
            config,
            detector,
            rng,
            sensor=sensor,
            category=category,
            noise=noise,
            technique=technique,
            noise_scale=noise_scale,
        )
    ]
    order = rng.permutation(len(found))
    percepts = noisy_percepts(
        found,
        rng,
        first_id=first_id,
        sensor=sensor,
        timestamp=timestamp,
        category=category,
        order=order,
    )
    yaw_vars = {
        p.percept_id: float(found[j].yaw_var)  # type: ignore[arg-type]
        for p, j in zip(percepts, order, strict=True)
    }
    return percepts, frame, yaw_vars


def measure_regions(
    frame: Frame, regions: Regions, indices: list[int], config: CameraConfig
) -> dict[str, np.ndarray]:
    """Return the full measurements (:func:`worlds.regions.measure`) of some regions.

    Indexed like ``indices``: centroid, principal axis, top surface and the rest,
    over every pixel of each of these regions only.
    """
    lut = np.full(len(regions.classes) + 1, -1, dtype=np.int64)
    lut[np.asarray(indices, dtype=np.int64) + 1] = np.arange(len(indices))
    return measure(
        replace(frame, depth=regions.depth),
        lut[regions.labels.ravel() + 1],
        len(indices),
        config,
    )


def measure_class(
    frame: Frame,
    regions: Regions,
    indices: list[int],
    robot: Pose2D,
    config: CameraConfig,
    detector: PixelDetector,
    rng: np.random.Generator,
    *,
    sensor: str,
    category: str,
    noise: NoiseModel | None = None,
    technique: Technique | None = None,
    noise_scale: float = 1.0,
) -> list[tuple[int, Measured]]:
    """Return the regions of ``indices`` as measured regions of one class.

    A region smaller than the camera's smallest detection is skipped, and each
    other one is missed with the camera's miss probability (one draw each, in
    order); the rest get their attributes, their label (for a class with a
    label reader) and their calibrated position and covariance.
    """
    class_sensor = detector.sensors[category]
    base = noise or class_sensor.noise
    model = scaled_noise(base, noise_scale)
    # The calibration holds the estimate's own error; the sensor noise drawn
    # on top (scaled by K) adds its variance.
    noise_cov = np.diag(model.position_var)
    whole = detector.errors(sensor, category)
    cut = detector.errors(sensor, category, cut=True)
    stats = measure_regions(frame, regions, indices, config)
    focal = focal_px(config.fov_deg, config.height)
    eye_robot = robot.to_frame(frame.eye[None, :])[0]
    centroids = robot.to_frame(stats["centroid"])
    distances = np.linalg.norm(centroids - eye_robot, axis=1)
    visible = visible_outlines(regions.labels, regions.depth, indices)
    # The calibrated correction and covariance of every region at once.
    axes = ray_axes_many(eye_robot, centroids)  # (n, 3, 3), columns r, l, v
    yaws = [attributes_of(stats, j, focal, robot, 1.0)["yaw"] for j in range(len(indices))]
    bins = [
        (cut if touches_border(box, config) else whole).at(
            float(d), aspect_of(yaw, eye_robot, c)
        )
        for box, d, yaw, c in zip(stats["bbox"], distances, yaws, centroids, strict=True)
    ]
    bias = np.array([b.bias for b in bins]).reshape(-1, 3)
    var = np.array([b.var for b in bins]).reshape(-1, 3)
    positions = centroids - np.einsum("nij,nj->ni", axes, bias)  # p = c − R b
    covs = np.einsum("nij,nj,nkj->nik", axes, var, axes)  # Σ = R diag(σ²) Rᵀ
    covs += noise_cov
    found: list[tuple[int, Measured]] = []
    for j, i in enumerate(indices):
        n = float(stats["pixels"][j])
        if n < config.min_pixels or rng.random() < config.miss_probability:
            continue
        box = tuple(int(v) for v in stats["bbox"][j])
        attributes = attributes_of(stats, j, focal, robot, float(visible[j]))
        attributes["distance"] = float(distances[j])
        attributes["yaw"] = (attributes["yaw"] - bins[j].yaw_bias) % 180.0
        if category in detector.label_classes:
            u0, v0, u1, v1 = box
            mask = regions.labels[v0 : v1 + 1, u0 : u1 + 1] == i
            label = read_label(frame, mask, box, config)  # type: ignore[arg-type]
            if label.value is not None:
                attributes["label"] = label.value
            if label.face_yaw is not None:
                # the face read, robot frame: a face without a label is the
                # label's only if it is the face the label would be on
                attributes["label_face"] = (
                    label.face_yaw - math.degrees(robot.yaw)
                ) % 360.0
        cov = 0.5 * (covs[j] + covs[j].T)
        measured = Measured(
            technique or class_sensor.technique,
            attributes,
            positions[j],
            box,  # type: ignore[arg-type]
            model,
            tuple(tuple(float(c) for c in row) for row in cov),
            bins[j].yaw_var + model.yaw_var,
        )
        found.append((i, measured))
    return found


def attributes_of(
    stats: dict[str, np.ndarray], i: int, focal: float, robot: Pose2D, visible: float
) -> dict[str, float]:
    """Return the measured attributes of region ``i`` of full measurements.

    As the oracle measures them (colour from the mean RGB, metric extents from
    the box and the mean depth) but the yaw: the principal axis of the region's
    top face (a box's top shows its footprint undistorted, while its front face
    seen from above is a line across it), before the calibration's correction.
    """
    hue, sat, val = colorsys.rgb_to_hsv(*(stats["rgb"][i] / 255.0))
    u0, v0, u1, v1 = stats["bbox"][i]
    scale = float(stats["depth"][i]) / focal  # length = pixels · z / f
    width, height = (u1 - u0 + 1) * scale, (v1 - v0 + 1) * scale
    sxx, syy, sxy = stats["top_moments"][i]
    yaw_world = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)  # principal axis
    return {
        "hue": hue * 360.0,
        "saturation": sat,
        "value": val,
        "width": float(width),
        "height": float(height),
        "size": float(max(width, height)),
        "yaw": float(np.degrees(yaw_world - robot.yaw) % 180.0),
        "visible_fraction": float(visible),
    }


def _paint_spurious(
    frame: Frame,
    regions: Regions,
    config: CameraConfig,
    detector: PixelDetector,
    category: str,
    count: int,
    rng: np.random.Generator,
) -> tuple[Frame, Regions, list[int]]:
    """Paint ``count`` spurious regions of the class on scenery; return them.

    Each patch has the class's training colour (shaded by a factor in [0.85,
    1]) and the pixel size its training size has at the depth of a random
    scenery pixel, and covers scenery pixels only; it is measured as a region
    of its own and is a percept of the requested class.
    """
    prototype = detector.classifier.prototypes.get(category)
    if prototype is None:
        return frame, regions, []
    scenery_ids = [i for i, c in enumerate(regions.classes) if c == NONE]
    scenery = np.isin(regions.labels, scenery_ids)
    free = np.flatnonzero(scenery)
    if not free.size:
        return frame, regions, []
    height, width = regions.labels.shape
    rgb = frame.rgb.copy()
    labels = regions.labels.copy()
    start = len(regions.classes)
    painted = []
    f = focal_px(config.fov_deg, height)
    size = float(prototype["size"])  # type: ignore[arg-type]
    colour = np.asarray(prototype["rgb"], dtype=float) * 255.0
    for k in range(count):
        v, u = divmod(int(free[rng.integers(free.size)]), width)
        shade = float(rng.uniform(0.85, 1.0))
        side = int(np.clip(round(size * f / float(frame.depth[v, u])), 3, height // 3))
        patch = np.zeros_like(scenery)
        patch[max(0, v - side // 2) : v + side // 2 + 1, max(0, u - side // 2) :][
            :, :side
        ] = True
        patch &= scenery
        if patch.sum() < config.min_pixels:
            continue
        rgb[patch] = np.clip(colour * shade, 0, 255).astype(rgb.dtype)
        labels[patch] = start + k
        painted.append(start + k)
    if not painted:
        return frame, regions, []
    frame = replace(frame, rgb=rgb)
    classes = [*regions.classes, *([category] * count)]
    return frame, replace(regions, labels=labels, classes=classes), painted
