"""The detectors a world can run, and the pixel detector's shipped configuration.

``pixels`` is the robot's detector: it sees the rendered colour and depth only
(:mod:`worlds.pixel_detector`). ``oracle`` reads the renderer's id buffer and
the true classes (:mod:`worlds.oracle`): the evaluator's reference and an
ablation (``--detector oracle``).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable

from worlds.calibration import CALIBRATION_FILE, Calibration, load_calibration
from worlds.classifier import MODEL_FILE, RegionClassifier, load_classifiers
from worlds.noise import NOISE
from worlds.pixel_detector import ClassSensor, PixelDetector
from worlds.scene import ObjectSpec

#: The detectors, the robot's first.
DETECTORS: tuple[str, ...] = ("pixels", "oracle")


@functools.lru_cache(maxsize=4)
def _classifiers(path: str) -> dict[str, RegionClassifier]:
    return load_classifiers(MODEL_FILE if not path else path)  # type: ignore[arg-type]


@functools.lru_cache(maxsize=4)
def _calibration(path: str) -> Calibration:
    return load_calibration(CALIBRATION_FILE if not path else path)  # type: ignore[arg-type]


def pixel_detector_for(
    world: str,
    specs: Iterable[ObjectSpec],
    *,
    classifier: RegionClassifier | None = None,
    calibration: Calibration | None = None,
) -> PixelDetector:
    """Return a world's pixel detector: its classifier, calibration and classes.

    Each class's technique and noise come from the object specifications of
    that class (the detector the world's designer chose for it, as a marker
    detector for the book cart); the label reader runs on the classes whose
    objects have a readable front face.

    Args:
        world: The world's name (keys the model and the calibration).
        specs: The world's object specifications.
        classifier: A classifier to use instead of the shipped one.
        calibration: A calibration to use instead of the shipped one.

    Raises:
        ValueError: If the shipped model has no classifier for the world.
    """
    if classifier is None:
        known = _classifiers("")
        if world not in known:
            raise ValueError(
                f"no trained pixel detector for world {world!r} in {MODEL_FILE.name} "
                f"(trained: {', '.join(sorted(known))}); use detector='oracle' or "
                "train one with `anchorplan experiment detector`"
            )
        classifier = known[world]
    sensors: dict[str, ClassSensor] = {}
    labelled = set()
    for spec in specs:
        if spec.category not in sensors:
            noise = spec.noise or NOISE[spec.technique]
            sensors[spec.category] = ClassSensor(spec.technique, noise)
        if spec.readable_front:
            labelled.add(spec.category)
    return PixelDetector(
        world,
        classifier,
        calibration if calibration is not None else _calibration(""),
        sensors,
        frozenset(labelled),
    )
