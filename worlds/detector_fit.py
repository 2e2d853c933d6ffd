"""Train the pixel detector's classifiers and calibrate its errors (offline).

EVALUATOR SIDE, like :mod:`worlds.detector_training` whose labelled views it
uses. :func:`train_classifier` fits one world's region classifier with
scikit-learn (a standardiser and a multilayer perceptron) and scores it by
5-fold cross-validation grouped by world seed (no seed in both the training and
the test part). :func:`calibrate` runs the trained detector over fresh seeds and
measures, per sensor, class and distance bin, the error of every correctly
classified region's position (with the sensor noise drawn as at run time)
against the object's true centre, and of its yaw and size; each class's
variances are then scaled, per distance bin where it has enough errors, so
that 95% of its calibration errors, each scored against the moments of the
other seeds, fall inside the 95% ellipse.
``anchorplan experiment detector`` runs both for every world.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from worlds.calibration import (
    CUT,
    DISTANCE_BINS,
    Calibration,
    ClassCalibration,
    ErrorBin,
    distance_bin,
    ray_axes,
    touches_border,
)
from worlds.classifier import FEATURES, NONE, RegionClassifier
from worlds.detector_training import Truth, View, collect
from worlds.detectors import pixel_detector_for
from worlds.geometry import focal_px
from worlds.noise import HAND_CAMERA_NOISE, perturb_position
from worlds.pixel_detector import (
    PixelDetector,
    Regions,
    attributes_of,
    measure_regions,
)
from worlds.world import BulletWorld

#: χ²₃ at 95%: a position error inside the 95% ellipse has d² below it.
CHI2_95 = float(chi2.ppf(0.95, 3))


@dataclass(frozen=True, slots=True)
class TrainingReport:
    """How one world's classifier was trained and how well it does.

    Attributes:
        world: The world.
        regions: Labelled regions used.
        images: Images they came from.
        classes: Class -> regions of it.
        cv_accuracy: Mean accuracy over the grouped 5-fold cross-validation.
        cv_per_class: Class -> cross-validated recall.
    """

    world: str
    regions: int
    images: int
    classes: dict[str, int]
    cv_accuracy: float
    cv_per_class: dict[str, float]


def _dataset(
    views: list[tuple[int, View]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows, labels, groups = [], [], []
    for seed, view in views:
        for k in range(len(view.truth)):
            rows.append(view.features[k])
            labels.append(view.truth[k])
            groups.append(seed)
    return np.array(rows), np.array(labels), np.array(groups)


def _prototypes(views: list[tuple[int, View]]) -> dict[str, dict[str, object]]:
    """Return each class's mean region colour and size over the training views."""
    colours: dict[str, list[np.ndarray]] = defaultdict(list)
    sizes: dict[str, list[float]] = defaultdict(list)
    for _, view in views:
        f = view.features
        for k, name in enumerate(view.truth):
            if name == NONE or view.sensor != "camera":
                continue
            colours[name].append(view.stats["rgb"][k] / 255.0)
            w, h = (
                math.exp(f[k, FEATURES.index("log_width")]),
                math.exp(f[k, FEATURES.index("log_height")]),
            )
            sizes[name].append(math.sqrt(w * h))
    return {
        name: {
            "rgb": [round(float(c), 4) for c in np.mean(colours[name], axis=0)],
            "size": round(float(np.median(sizes[name])), 4),
        }
        for name in sorted(colours)
    }


def train_classifier(
    world: BulletWorld, seeds: range, views: int = 12
) -> tuple[RegionClassifier, TrainingReport]:
    """Fit one world's region classifier on labelled views of ``seeds``.

    Args:
        world: The world (its detector is not used; it is reset per seed).
        seeds: World seeds to render.
        views: Head-camera views per seed.

    Returns:
        The classifier and its report.

    Raises:
        ValueError: If the views hold fewer than two classes.
    """
    from sklearn.model_selection import GroupKFold, cross_val_predict
    from sklearn.neural_network import MLPClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    data = list(collect(world, seeds, views=views))
    x, y, groups = _dataset(data)
    classes = sorted(set(y))
    if len(classes) < 2 or NONE not in classes:
        raise ValueError(f"{world.name}: the views hold too few classes: {classes}")

    def model():
        return make_pipeline(
            StandardScaler(),
            MLPClassifier(
                hidden_layer_sizes=(32, 16),
                max_iter=1500,
                alpha=1e-3,
                random_state=0,
            ),
        )

    folds = GroupKFold(n_splits=min(5, len(set(groups))))
    predicted = cross_val_predict(model(), x, y, groups=groups, cv=folds)
    per_class = {c: float(np.mean(predicted[y == c] == c)) for c in classes}
    fitted = model().fit(x, y)
    scaler, mlp = fitted[0], fitted[1]
    weights = [np.asarray(w, dtype=float) for w in mlp.coefs_]
    biases = [np.asarray(b, dtype=float) for b in mlp.intercepts_]
    if weights[-1].shape[1] == 1:
        # Two classes: one logistic output z; softmax([0, z]) is its sigmoid.
        weights[-1] = np.hstack([np.zeros_like(weights[-1]), weights[-1]])
        biases[-1] = np.concatenate([[0.0], biases[-1]])
    classifier = RegionClassifier(
        tuple(str(c) for c in mlp.classes_),
        np.asarray(scaler.mean_, dtype=float),
        np.asarray(scaler.scale_, dtype=float),
        tuple(weights),
        tuple(biases),
        _prototypes(data),
        float(np.mean(predicted == y)),
    )
    report = TrainingReport(
        world.name,
        len(y),
        len(data),
        {str(c): int(np.sum(y == c)) for c in classes},
        classifier.cv_accuracy,
        {str(c): v for c, v in per_class.items()},
    )
    return classifier, report


@dataclass(frozen=True, slots=True)
class Sample:
    """One calibration error: where it was measured and how far off it was."""

    sensor: str
    category: str
    distance: float
    error: np.ndarray  # position error in ray axes (range, lateral, vertical)
    yaw_error: float
    size_error: float
    seed: int  # the world seed of its view


def reference(truth: Truth, view: View) -> np.ndarray:
    """Return the point a view's sensor measures of an object (robot frame).

    The hand camera's fine approach measures the top face; a monocular camera
    the ground under the ray through the object (it cannot tell an object's
    height: the height ambiguity stays out of its covariance, the road
    constraint of the traffic scenario resolves it); the head camera the object.
    """
    if view.sensor == "hand_camera":
        return truth.top
    if view.config.monocular:
        return truth.ground
    return truth.centre


def errors_of(
    view: View,
    detector: PixelDetector,
    classes: list[str],
    rng: np.random.Generator,
    seed: int = 0,
) -> list[Sample]:
    """Return the errors of a view's correctly classified regions.

    A region counts when its class is its majority object's and that object
    owns at least half its pixels; its centroid gets the sensor noise the
    detector draws at run time (the class's model, the hand camera's for the
    hand camera).
    """
    out: list[Sample] = []
    eye = view.robot.to_frame(view.frame.eye[None, :])[0]
    regions = Regions(view.labels, view.depth, view.stats, view.features, classes)
    chosen = [
        k
        for k, name in enumerate(classes)
        if name != NONE
        and view.owner[k] is not None
        and view.truth[k] == name
        and view.purity[k] >= 0.5
        and view.stats["pixels"][k] >= view.config.min_pixels
    ]
    if not chosen:
        return out
    stats = measure_regions(view.frame, regions, chosen, view.config)
    centroids = view.robot.to_frame(stats["centroid"])
    focal = focal_px(view.config.fov_deg, view.config.height)
    for j, k in enumerate(chosen):
        owner = view.owner[k]
        assert owner is not None
        truth = view.objects[owner]
        category = truth.category
        centre = reference(truth, view)
        noise = (
            HAND_CAMERA_NOISE
            if view.sensor == "hand_camera"
            else detector.sensors[category].noise
        )
        measured = perturb_position(centroids[j], noise, rng)
        distance = float(np.linalg.norm(centroids[j] - eye))
        axes = ray_axes(eye, centroids[j])
        attributes = attributes_of(stats, j, focal, view.robot, 1.0)
        yaw_error = (attributes["yaw"] - math.degrees(truth.yaw) + 90.0) % 180.0 - 90.0
        size_error = attributes["size"] / truth.extent - 1.0
        out.append(
            Sample(
                view.sensor,
                category
                + (CUT if touches_border(stats["bbox"][j], view.config) else ""),
                distance,
                axes.T @ (measured - centre),
                yaw_error,
                size_error,
                seed,
            )
        )
    return out


def _moments(members: list[Sample]) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the mean and variance (per ray axis) of some errors, None if < 2."""
    if len(members) < 2:
        return None
    e = np.array([m.error for m in members])
    return e.mean(axis=0), np.maximum(e.var(axis=0, ddof=1), 1e-6)


#: A distance bin with at least this many held-out errors gets a scale of its
#: own; a sparser one takes its class's.
MIN_BIN_ERRORS = 20


def held_out_d2(group: list[Sample]) -> dict[int, list[float]]:
    """Return, per distance bin, each error's d² against the moments fitted without its seed.

    Leave one world seed out: an error is scored against the bias and variance
    of its distance bin fitted on the other seeds' errors (their whole class
    when its bin has fewer than two of them), as a fresh seed's error will be.
    Errors of a class seen on one seed only are scored in-sample.
    """
    seeds = sorted({s.seed for s in group})
    d2: dict[int, list[float]] = defaultdict(list)
    for seed in seeds:
        rest = [s for s in group if s.seed != seed] if len(seeds) > 1 else group
        pooled = _moments(rest)
        if pooled is None:
            continue
        by_bin: dict[int, list[Sample]] = defaultdict(list)
        for s in rest:
            by_bin[distance_bin(s.distance)].append(s)
        moments = {k: _moments(members) for k, members in by_bin.items()}
        for s in group:
            if s.seed != seed:
                continue
            k = distance_bin(s.distance)
            bias, var = moments.get(k) or pooled
            d2[k].append(float((((s.error - bias) ** 2) / var).sum()))
    return d2


def _scale(d2: list[float]) -> float:
    """Return the variance factor that puts 95% of these d² inside the 95% ellipse."""
    return max(float(np.quantile(d2, 0.95)) / CHI2_95, 1e-3)


def fit_calibration(samples: list[Sample], world: str) -> dict[str, ClassCalibration]:
    """Return the calibration entries of one world from its error samples.

    Per sensor, class and distance bin the errors' mean (the bias) and
    variance, scaled so that 95% of the errors, each scored against the
    moments of the other seeds (:func:`held_out_d2`), lie in the 95% ellipse:
    the coverage a fresh seed sees, not the fit's own. A bin with at least
    :data:`MIN_BIN_ERRORS` errors has a factor of its own (the errors of a
    close view and of a far one spread differently); the others share their
    class's.
    """
    grouped: dict[tuple[str, str], list[Sample]] = defaultdict(list)
    for s in samples:
        grouped[(s.sensor, s.category)].append(s)
    entries = {}
    for (sensor, category), group in sorted(grouped.items()):
        by_bin: dict[int, list[Sample]] = defaultdict(list)
        for s in group:
            by_bin[distance_bin(s.distance)].append(s)
        raw: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        for k, members in by_bin.items():
            found = _moments(members)
            if found is not None:
                raw[k] = found
        d2 = held_out_d2(group)
        if not raw or not d2:
            continue
        pooled = _scale([v for values in d2.values() for v in values])
        scales = {
            k: _scale(values) if len(values) >= MIN_BIN_ERRORS else pooled
            for k, values in d2.items()
        }
        bins: list[ErrorBin | None] = []
        for k in range(len(DISTANCE_BINS) + 1):
            if k not in raw:
                bins.append(None)
                continue
            bias, var = raw[k]
            members = by_bin[k]
            yaw = np.array([m.yaw_error for m in members])
            size = np.array([m.size_error for m in members])
            bins.append(
                ErrorBin(
                    len(members),
                    tuple(round(float(b), 6) for b in bias),  # type: ignore[arg-type]
                    tuple(float(f"{v * scales.get(k, pooled):.4g}") for v in var),  # type: ignore[arg-type]
                    float(f"{float(np.mean(yaw**2)):.4g}"),
                    float(f"{float(np.var(size)):.4g}"),
                )
            )
        try:
            entries[f"{world}/{sensor}/{category}"] = ClassCalibration(tuple(bins))
        except ValueError:
            continue  # too few errors in every bin: no entry
    return entries


def calibrate(
    world: BulletWorld,
    classifier: RegionClassifier,
    seeds: range,
    views: int = 12,
) -> tuple[dict[str, ClassCalibration], list[Sample]]:
    """Measure one world's detector errors over ``seeds`` and fit its entries.

    Returns:
        The entries and the samples they were fitted on.
    """
    specs = [o.spec for o in world._objects.values()]
    detector = pixel_detector_for(
        world.name, specs, classifier=classifier, calibration=Calibration()
    )
    samples: list[Sample] = []
    rng = np.random.default_rng((seeds.start, 0xCA11))
    for seed, view in collect(world, seeds, views=views):
        classes = classifier.predict(view.features)
        samples += errors_of(view, detector, classes, rng, seed)
    return fit_calibration(samples, world.name), samples
