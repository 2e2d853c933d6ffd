"""What class a region is: features measured from its pixels, and a learned classifier.

:func:`region_features` turns the measured regions (:func:`worlds.regions.measure`)
into one row of :data:`FEATURES` each: colour, metric size and area, how much of
its box it fills, how high its points lie above the ground, its share of
label-white pixels, how steeply the camera looks down and whether it touches the
image border. :class:`RegionClassifier` is a small multilayer perceptron trained
with scikit-learn on regions of rendered scenes, labelled by the evaluator's id
buffer (``anchorplan experiment detector``); it is shipped as JSON
(``worlds/detector_model.json``) and evaluated here with numpy, a few
microseconds a region. Each world has its own classes, those of its objects
plus ``none`` (scenery).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from worlds.geometry import focal_px

#: The feature columns, in order.
FEATURES: tuple[str, ...] = (
    "chroma_x",
    "chroma_y",
    "saturation",
    "value",
    "log_width",
    "log_height",
    "log_area",
    "fill",
    "low",
    "high",
    "white",
    "down",
    "border",
)

#: The class of a region that is no object (floor, walls, roads, shelves).
NONE = "none"

#: The shipped model: one classifier per world.
MODEL_FILE = Path(__file__).with_name("detector_model.json")


def region_features(
    stats: dict[str, np.ndarray],
    basis: np.ndarray,
    fov_deg: float,
    shape: tuple[int, int],
) -> np.ndarray:
    """Return one row of :data:`FEATURES` per measured region.

    Args:
        stats: The arrays of :func:`worlds.regions.measure`.
        basis: The camera basis (rows forward, right, up).
        fov_deg: Vertical field of view (degrees).
        shape: Image (height, width).

    Returns:
        An array (regions × features).
    """
    height, width = shape
    rgb = stats["rgb"] / 255.0
    hi, lo = rgb.max(axis=1), rgb.min(axis=1)
    sat = (hi - lo) / np.maximum(hi, 1e-6)
    hue = _hue(rgb, hi, lo)
    bbox = stats["bbox"]
    extent = (bbox[:, 2:] - bbox[:, :2] + 1).astype(float)
    scale = stats["depth"] / focal_px(fov_deg, height)  # metres per pixel
    metric = extent * scale[:, None]
    pixels = stats["pixels"]
    border = (
        (bbox[:, 0] == 0)
        | (bbox[:, 1] == 0)
        | (bbox[:, 2] == width - 1)
        | (bbox[:, 3] == height - 1)
    )
    return np.column_stack(
        [
            sat * np.cos(hue),
            sat * np.sin(hue),
            sat,
            hi,
            np.log(np.maximum(metric[:, 0], 1e-3)),
            np.log(np.maximum(metric[:, 1], 1e-3)),
            np.log(np.maximum(pixels * scale * scale, 1e-6)),
            pixels / np.maximum(extent[:, 0] * extent[:, 1], 1.0),
            stats["low"],
            stats["high"],
            stats["white"] / np.maximum(pixels, 1.0),
            np.full(len(pixels), -float(basis[0][2])),
            border.astype(float),
        ]
    )


def _hue(rgb: np.ndarray, hi: np.ndarray, lo: np.ndarray) -> np.ndarray:
    """Return the hue (radians) of each RGB row in [0, 1] (0 for greys)."""
    r, g, b = rgb.T
    span = np.maximum(hi - lo, 1e-9)
    h = np.where(
        hi == r,
        ((g - b) / span) % 6.0,
        np.where(hi == g, (b - r) / span + 2.0, (r - g) / span + 4.0),
    )
    return np.where(hi - lo > 1e-9, h * (math.pi / 3.0), 0.0)


@dataclass(frozen=True, slots=True, eq=False)
class RegionClassifier:
    """A standardiser and a ReLU multilayer perceptron with a softmax output.

    Attributes:
        classes: Class names, in output order (one is :data:`NONE`).
        mean: Feature means of the standardiser.
        scale: Feature scales of the standardiser.
        weights: Weight matrices, input to output.
        biases: Bias vectors, one per weight matrix.
        prototypes: Class -> mean ``rgb`` (in [0, 1]) and ``size`` (m) of the
            training regions of that class (the false-positive knob paints
            spurious regions with them).
        cv_accuracy: Cross-validated accuracy of the training run.

    Raises:
        ValueError: If the shapes do not chain or the classes lack ``none``.
    """

    classes: tuple[str, ...]
    mean: np.ndarray
    scale: np.ndarray
    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    prototypes: dict[str, dict[str, object]]
    cv_accuracy: float

    def __post_init__(self) -> None:
        if NONE not in self.classes:
            raise ValueError(f"a region classifier needs the class {NONE!r}")
        if self.mean.shape != (len(FEATURES),) or self.scale.shape != self.mean.shape:
            raise ValueError(f"the standardiser needs {len(FEATURES)} features")
        width = len(FEATURES)
        for w, b in zip(self.weights, self.biases, strict=True):
            if w.shape[0] != width or b.shape != (w.shape[1],):
                raise ValueError("the perceptron's layers do not chain")
            width = w.shape[1]
        if width != len(self.classes):
            raise ValueError("the perceptron's output is not one value per class")

    def probabilities(self, features: np.ndarray) -> np.ndarray:
        """Return class probabilities (regions × classes).

        >>> c = RegionClassifier(("none", "cup"), np.zeros(13), np.ones(13),
        ...     (np.zeros((13, 2)),), (np.array([0.0, 1.0]),), {}, 1.0)
        >>> c.probabilities(np.zeros((1, 13))).round(3).tolist()
        [[0.269, 0.731]]
        """
        x = (features - self.mean) / self.scale
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w + b
            if k < len(self.weights) - 1:
                x = np.maximum(x, 0.0)  # ReLU
        x -= x.max(axis=1, keepdims=True)
        e = np.exp(x)
        return e / e.sum(axis=1, keepdims=True)  # softmax

    def predict(self, features: np.ndarray) -> list[str]:
        """Return the most probable class of each region."""
        if not len(features):
            return []
        best = self.probabilities(features).argmax(axis=1)
        return [self.classes[i] for i in best]

    def to_json(self) -> dict[str, object]:
        """Return the classifier as plain data (the model file's entry)."""
        return {
            "features": list(FEATURES),
            "classes": list(self.classes),
            "mean": self.mean.tolist(),
            "scale": self.scale.tolist(),
            "weights": [w.tolist() for w in self.weights],
            "biases": [b.tolist() for b in self.biases],
            "prototypes": self.prototypes,
            "cv_accuracy": self.cv_accuracy,
        }

    @classmethod
    def from_json(cls, data: dict) -> RegionClassifier:
        """Return the classifier a model file entry describes.

        Raises:
            ValueError: If its features are not :data:`FEATURES` or it is malformed.
        """
        if tuple(data.get("features", ())) != FEATURES:
            raise ValueError(
                "the model's features are not this version's; retrain it with "
                "`anchorplan experiment detector`"
            )
        return cls(
            tuple(data["classes"]),
            np.asarray(data["mean"], dtype=float),
            np.asarray(data["scale"], dtype=float),
            tuple(np.asarray(w, dtype=float) for w in data["weights"]),
            tuple(np.asarray(b, dtype=float) for b in data["biases"]),
            dict(data["prototypes"]),
            float(data["cv_accuracy"]),
        )


def load_classifiers(path: Path = MODEL_FILE) -> dict[str, RegionClassifier]:
    """Return the classifiers of a model file: world name -> classifier.

    Raises:
        ValueError: If the file is missing or malformed, naming it.
    """
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        return {
            name: RegionClassifier.from_json(entry)
            for name, entry in data["worlds"].items()
        }
    except (OSError, KeyError, TypeError, json.JSONDecodeError) as error:
        raise ValueError(f"{path}: not a detector model file ({error})") from None
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None
