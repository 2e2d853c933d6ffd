"""Score the pixel detector against the evaluator's id buffer (``bench detector``).

EVALUATOR SIDE. Over labelled views of fresh seeds (from 30000,
:data:`worlds.detector_training.BENCH_SEEDS`) of one world, the world's own
pixel detector classifies every region from its pixels; the id buffer says
what each region truly is. Per class:

- **precision**: detections of the class whose majority object is of the class
  and owns at least half their pixels, over all detections of the class;
- **recall**: objects of the class showing at least :data:`VISIBLE_PIXELS`
  pixels in the id buffer that own such a detection, over those objects;
- **coverage**: the share of correct detections whose position error (the
  calibrated position with the sensor noise drawn as at run time, against the
  point the sensor measures, :func:`worlds.detector_fit.reference`) lies inside
  the reported 95% ellipse,
  ``eᵀ Σ⁻¹ e ≤ χ²₃(0.95)``.

The frame rate is the detector's CPU time per image (segmentation included,
the render not) against the oracle's on the same frames.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from worlds.camera import Frame
from worlds.detector_fit import CHI2_95, reference
from worlds.detector_training import View, collect
from worlds.noise import HAND_CAMERA_NOISE
from worlds.oracle import detect as detect_oracle
from worlds.pixel_detector import (
    PixelDetector,
    Regions,
    find_regions,
    measure_class,
)
from worlds.world import BulletWorld

#: An object counts for recall when it shows at least this many pixels.
VISIBLE_PIXELS = 50


@dataclass(slots=True)
class ClassScore:
    """Counts of one class over the views scored."""

    detections: int = 0
    correct: int = 0
    objects: int = 0
    found: int = 0
    inside: int = 0
    located: int = 0

    @property
    def precision(self) -> float:
        """Correct detections over detections (1 without detections)."""
        return self.correct / self.detections if self.detections else 1.0

    @property
    def recall(self) -> float:
        """Objects found over visible objects (1 without objects)."""
        return self.found / self.objects if self.objects else 1.0

    @property
    def coverage(self) -> float:
        """Correct detections inside their 95% ellipse (NaN without any)."""
        return self.inside / self.located if self.located else float("nan")


@dataclass(slots=True)
class WorldScore:
    """The scores of one world: per (sensor, class), and the timings."""

    world: str
    images: int = 0
    classes: dict[tuple[str, str], ClassScore] = field(default_factory=dict)
    pixel_s: float = 0.0
    oracle_s: float = 0.0
    timed: int = 0


def score_view(
    view: View,
    detector: PixelDetector,
    result: WorldScore,
    rng: np.random.Generator,
) -> None:
    """Add one labelled view's detections to the world's score.

    The view's regions are the pixel segmenter's (the same the detector
    finds); the detector's classifier names them and :func:`measure_class`
    measures them as at run time.
    """
    frame = replace(view.frame, seg=None)
    classes = detector.classifier.predict(view.features)
    regions = Regions(view.labels, view.depth, view.stats, view.features, classes)
    noise = HAND_CAMERA_NOISE if view.sensor == "hand_camera" else None
    calibrated = detector.calibration.entries
    for category in detector.categories:
        if f"{detector.world}/{view.sensor}/{category}" not in calibrated:
            continue  # a class this sensor is never asked for
        counts = result.classes.setdefault((view.sensor, category), ClassScore())
        indices = [i for i, c in enumerate(classes) if c == category]
        measured = dict(
            measure_class(
                frame,
                regions,
                indices,
                view.robot,
                view.config,
                detector,
                rng,
                sensor=view.sensor,
                category=category,
                noise=noise,
            )
        )
        hit: set[str] = set()
        for i in indices:
            counts.detections += 1
            owner = view.owner[i]
            if owner is None or view.purity[i] < 0.5:
                continue
            if view.objects[owner].category != category:
                continue
            counts.correct += 1
            hit.add(owner)
            if i in measured:
                m = measured[i]
                sd = np.sqrt(m.noise.position_var)
                point = reference(view.objects[owner], view)
                e = m.position + rng.normal(0.0, 1.0, 3) * sd - point
                counts.located += 1
                counts.inside += float(e @ np.linalg.solve(np.asarray(m.cov), e)) <= (
                    CHI2_95
                )
        for name, truth in view.objects.items():
            if truth.category == category and truth.visible >= VISIBLE_PIXELS:
                counts.objects += 1
                counts.found += name in hit


def _time_detectors(
    world: BulletWorld, detector: PixelDetector, frame: Frame, category: str
) -> tuple[float, float]:
    """Return the CPU seconds of one pixel and one oracle detection on a frame."""
    rng = np.random.default_rng(0)
    start = time.process_time()
    find_regions(replace(frame, seg=None), world.camera_config, detector)
    pixel = time.process_time() - start
    targets = world._targets(category)
    start = time.process_time()
    detect_oracle(
        frame,
        targets,
        world._truth,
        world.camera_config,
        rng,
        sensor="camera",
        category=category,
        timestamp=0.0,
        first_id=0,
    )
    return pixel, time.process_time() - start


def score(
    world: BulletWorld, detector: PixelDetector, seeds: range, views: int = 10
) -> WorldScore:
    """Score a world's pixel detector over labelled views of ``seeds``."""
    result = WorldScore(world.name)
    rng = np.random.default_rng((seeds.start, 0xBE7C))
    for _, view in collect(world, seeds, views=views):
        score_view(view, detector, result, rng)
        result.images += 1
        if view.sensor == "camera":
            pixel, oracle = _time_detectors(
                world, detector, view.frame, detector.categories[0]
            )
            result.pixel_s += pixel
            result.oracle_s += oracle
            result.timed += 1
    return result


def summary(result: WorldScore) -> dict[str, object]:
    """Return a world's score as plain data (per sensor and class)."""
    rows = {}
    for (sensor, category), c in sorted(result.classes.items()):
        rows[f"{sensor}/{category}"] = {
            "detections": c.detections,
            "precision": round(c.precision, 4),
            "objects": c.objects,
            "recall": round(c.recall, 4),
            "coverage": None if np.isnan(c.coverage) else round(c.coverage, 4),
            "located": c.located,
        }
    per_image = lambda s: s / max(result.timed, 1)  # noqa: E731
    return {
        "world": result.world,
        "images": result.images,
        "classes": rows,
        "pixel_ms": round(1000.0 * per_image(result.pixel_s), 3),
        "oracle_ms": round(1000.0 * per_image(result.oracle_s), 3),
    }
