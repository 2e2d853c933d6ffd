"""Train the pixel detector's classifiers and calibrate its errors (offline).

EVALUATOR SIDE, like :mod:`worlds.detector_training` whose labelled views it
uses. :func:`train_classifier` fits one world's region classifier with
scikit-learn (a standardiser and a multilayer perceptron) and scores it by
5-fold cross-validation grouped by world seed (no seed in both the training and
the test part). :func:`calibrate` runs the trained detector over fresh seeds and
measures, per sensor, class, distance bin and view (distance and aspect), the
error of every correctly classified region's position and yaw against the
object's true centre and long axis, before and with the sensor noise drawn as
at run time, and of its size; the estimate's own variances are then scaled,
per bin where it has enough errors, so that 90% of its calibration errors,
each scored against the moments of the other seeds and its noise, fall inside
the 90% ellipse (the 95% ellipse then holds 90-98% of fresh errors).
``anchorplan experiment detector`` runs both for every world.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import chi2

from worlds.calibration import (
    ASPECT_BINS,
    CUT,
    DISTANCE_BINS,
    VIEW_DISTANCE_BINS,
    Calibration,
    ClassCalibration,
    ErrorBin,
    aspect_bin,
    aspect_of,
    axial_mean,
    distance_bin,
    ray_axes,
    touches_border,
    yaw_difference,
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
    yaw_error: float  # measured (sensor noise drawn) minus true long axis, deg
    size_error: float
    seed: int  # the world seed of its view
    aspect: float = 0.0  # measured long axis against the ray, deg (aspect_of)
    #: The estimate's own errors, before the sensor noise: position (ray axes)
    #: and yaw (deg).
    clean: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw_clean: float = 0.0
    #: The sensor noise's covariance in ray axes (m²).
    noise: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    @property
    def view(self) -> tuple[int, int]:
        """Return its view bins (view distance and aspect)."""
        return distance_bin(self.distance, VIEW_DISTANCE_BINS), aspect_bin(self.aspect)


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
    owns at least half its pixels. Each sample keeps the estimate's own error
    (``clean``, ``yaw_clean``), the error with the sensor noise the detector
    draws at run time (the class's model, the hand camera's for the hand
    camera) and that noise's covariance.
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
        yaw_clean = float(yaw_difference(attributes["yaw"], math.degrees(truth.yaw)))
        yaw = attributes["yaw"] + math.sqrt(noise.yaw_var) * float(rng.normal())
        yaw_error = float(yaw_difference(yaw, math.degrees(truth.yaw)))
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
                aspect_of(attributes["yaw"], eye, centroids[j]),
                axes.T @ (centroids[j] - centre),
                yaw_clean,
                axes.T @ np.diag(noise.position_var) @ axes,
            )
        )
    return out


#: The standard deviation of a Gaussian per median absolute deviation.
MAD_SIGMA = 1.4826

#: A bin with at least this many held-out errors gets a scale of its own; a
#: sparser one takes its class's.
MIN_BIN_ERRORS = 20


def _moments(members: list[Sample]) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the bias and variance (per ray axis) of some errors, None if < 2.

    Of the estimate's own errors (the sensor noise apart: the detector adds
    its known covariance). Robust ones: the median and the squared scaled
    median absolute deviation (the variance of a Gaussian with that spread),
    so that a few gross errors (a region merged with a neighbour) do not widen
    every error's variance; the coverage scale (:func:`fit_calibration`) then
    accounts for the tails.
    """
    if len(members) < 2:
        return None
    e = np.array([m.clean for m in members])
    centre = np.median(e, axis=0)
    spread = MAD_SIGMA * np.median(np.abs(e - centre), axis=0)
    return centre, np.maximum(spread**2, 1e-8)


def _yaw_moments(errors: np.ndarray) -> tuple[float, float]:
    """Return the yaw errors' bias and variance (deg, deg²; axes mod 180).

    The bias is the median about the axial mean, the variance the squared
    scaled median absolute deviation about it (as :func:`_moments`: a few
    flipped axes do not widen it).

    >>> bias, var = _yaw_moments(np.array([-2.0, -1.0, 0.0, 1.0, 2.0, 80.0]))
    >>> round(bias, 6), round(var, 3)
    (0.5, 4.946)
    """
    centre = axial_mean(errors)
    offsets = yaw_difference(errors, centre)
    bias = float(yaw_difference(centre + float(np.median(offsets)), 0.0))
    spread = MAD_SIGMA * float(np.median(np.abs(yaw_difference(errors, bias))))
    return bias, spread**2


def held_out_residuals(
    group: list[Sample], key: Callable[[Sample], Hashable] | None = None
) -> dict[Hashable, list[tuple[np.ndarray, np.ndarray, np.ndarray]]]:
    """Return, per bin, each error's residual and variances fitted without its seed.

    Leave one world seed out: an error (sensor noise drawn) is scored against
    the bias and estimate variance of its bin (``key``; by default its distance
    bin) fitted on the other seeds' errors (their whole class when its bin has
    fewer than two of them), as a fresh seed's error will be, and its own
    sensor noise covariance. Errors of a class seen on one seed only are
    scored in-sample. Each item is ``(error − bias, variance, noise)``.
    """
    if key is None:
        key = _distance_key
    seeds = sorted({s.seed for s in group})
    out: dict[Hashable, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = defaultdict(
        list
    )
    for seed in seeds:
        rest = [s for s in group if s.seed != seed] if len(seeds) > 1 else group
        pooled = _moments(rest)
        if pooled is None:
            continue
        by_bin: dict[Hashable, list[Sample]] = defaultdict(list)
        for s in rest:
            by_bin[key(s)].append(s)
        moments = {k: _moments(members) for k, members in by_bin.items()}
        for s in group:
            if s.seed != seed:
                continue
            k = key(s)
            bias, var = moments.get(k) or pooled
            out[k].append((s.error - bias, var, s.noise))
    return out


def held_out_d2(
    group: list[Sample], key: Callable[[Sample], Hashable] | None = None
) -> dict[Hashable, list[float]]:
    """Return, per bin, each error's d² against the covariance fitted without its seed.

    The covariance is the bin's estimate variance plus the error's sensor
    noise (:func:`held_out_residuals`), unscaled.
    """
    return {
        k: _d2(items, 1.0).tolist()
        for k, items in held_out_residuals(group, key).items()
    }


def _d2(
    items: list[tuple[np.ndarray, np.ndarray, np.ndarray]], scale: float
) -> np.ndarray:
    """Return the d² of residuals against ``scale`` × their variance plus their noise."""
    r = np.array([i[0] for i in items])
    cov = np.array([np.diag(i[1]) for i in items]) * scale + np.array(
        [i[2] for i in items]
    )
    return np.einsum("ni,ni->n", r, np.linalg.solve(cov, r[:, :, None])[:, :, 0])


def _distance_key(s: Sample) -> Hashable:
    """Return a sample's distance bin."""
    return distance_bin(s.distance)


def _view_key(s: Sample) -> Hashable:
    """Return a sample's distance and aspect bins."""
    return s.view


#: The level the coverage scale is fitted at: the share of held-out errors
#: inside the ellipse of that level. Below 95%, so that the tails (a few
#: gross errors, some views of a bin unlike the rest) do not inflate the
#: variance of every error; the 95% ellipse then holds 90-98% of them.
SCALE_LEVEL = 0.9


def _scale(items: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> float:
    """Return the estimate variance's factor that puts the held-out errors inside.

    The factor ``s`` of ``s Σ_estimate + Σ_noise`` at which the
    :data:`SCALE_LEVEL` quantile of the held-out errors' d² is the χ²₃ point
    of that level (a bisection in log ``s``; the sensor noise is known and not
    scaled).
    """
    low, high = math.log(1e-3), math.log(1e4)
    target = float(chi2.ppf(SCALE_LEVEL, 3))

    def quantile(log_s: float) -> float:
        return float(np.quantile(_d2(items, math.exp(log_s)), SCALE_LEVEL))

    if quantile(low) <= target:
        return math.exp(low)
    if quantile(high) > target:
        return math.exp(high)
    for _ in range(40):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if quantile(mid) > target else (low, mid)
    return math.exp(high)


def _error_bin(members: list[Sample], scale: float) -> ErrorBin | None:
    """Return the moments of some errors as a bin, the position variance scaled."""
    found = _moments(members)
    if found is None:
        return None
    bias, var = found
    yaw_bias, yaw_var = _yaw_moments(np.array([m.yaw_clean for m in members]))
    size = np.array([m.size_error for m in members])
    return ErrorBin(
        len(members),
        tuple(round(float(b), 6) for b in bias),  # type: ignore[arg-type]
        tuple(float(f"{v * scale:.4g}") for v in var),  # type: ignore[arg-type]
        float(f"{yaw_var:.4g}"),
        float(f"{float(np.var(size)):.4g}"),
        round(yaw_bias, 3),
    )


def _scales(
    residuals: dict[Hashable, list[tuple[np.ndarray, np.ndarray, np.ndarray]]],
    pooled: float,
) -> dict[Hashable, float]:
    """Return each bin's variance factor: its own with enough errors, else ``pooled``."""
    return {
        k: _scale(items) if len(items) >= MIN_BIN_ERRORS else pooled
        for k, items in residuals.items()
    }


def fit_calibration(samples: list[Sample], world: str) -> dict[str, ClassCalibration]:
    """Return the calibration entries of one world from its error samples.

    Per sensor, class and distance bin, and per view (a distance and aspect
    bin), the estimate's bias and variance (the sensor noise apart: the
    detector adds its covariance). The variance is scaled so that
    :data:`SCALE_LEVEL` of the errors with the sensor noise drawn, each scored
    against the moments of the other seeds of its bin and its own noise
    (:func:`held_out_residuals`), lie in the ellipse of that level: the
    coverage a fresh seed sees, not the fit's own. A bin with at least
    :data:`MIN_BIN_ERRORS` errors has a factor of its own (the errors of a
    close view and of a far one spread differently); the others share their
    class's. The yaw's bias and its variance about it are the estimate's own
    (robust, mod 180; the
    detector adds the sensor's yaw variance).
    """
    grouped: dict[tuple[str, str], list[Sample]] = defaultdict(list)
    for s in samples:
        grouped[(s.sensor, s.category)].append(s)
    entries = {}
    for (sensor, category), group in sorted(grouped.items()):
        residuals = held_out_residuals(group)
        if not residuals:
            continue
        pooled = _scale([i for items in residuals.values() for i in items])
        scales = _scales(residuals, pooled)
        view_scales = _scales(held_out_residuals(group, _view_key), pooled)
        by_bin: dict[int, list[Sample]] = defaultdict(list)
        by_view: dict[tuple[int, int], list[Sample]] = defaultdict(list)
        for s in group:
            by_bin[distance_bin(s.distance)].append(s)
            by_view[s.view].append(s)
        bins = tuple(
            _error_bin(by_bin[k], scales.get(k, pooled)) if k in by_bin else None
            for k in range(len(DISTANCE_BINS) + 1)
        )
        # The hand camera looks straight down: a ray has no bearing there, so
        # no aspect, and its entries have distance bins only.
        views = (
            ()
            if sensor == "hand_camera"
            else tuple(
                tuple(
                    _error_bin(by_view[(k, a)], view_scales.get((k, a), pooled))
                    if (k, a) in by_view
                    else None
                    for a in range(len(ASPECT_BINS) + 1)
                )
                for k in range(len(VIEW_DISTANCE_BINS) + 1)
            )
        )
        try:
            entries[f"{world}/{sensor}/{category}"] = ClassCalibration(bins, views)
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
