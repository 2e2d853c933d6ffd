"""Fit a :class:`~anchoring.smell.SmellModel` and measure it, with scikit-learn.

Pure: readings and labels in, a model and a report out; nothing is read or written.
The classifier is scikit-learn's logistic regression on standardised log readings,
calibrated by Platt scaling on cross-validated decisions
(``CalibratedClassifierCV(method="sigmoid", ensemble=False)``); its fitted numbers
are copied into a :class:`SmellModel`, which computes the same probabilities in
numpy (the tests compare the two). The fit draws no random numbers, so the same
readings give the same model.

The report is measured by grouped cross-validation: the readings of one group
(one sensor unit, i.e. one world with its own drift) are never split between the
training and the held-out folds, so the figures say how the model does on a nose
it has not seen. It gives the accuracy, the Brier score and reliability bins on the
held-out readings the model knows, and how many held-out readings it called
unknown; given strata (the sensor condition of each reading, such as its noise
scale), the same figures for each stratum.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from anchoring.smell import SmellModel, features


@dataclass(frozen=True, slots=True)
class TrainingConfig:
    """How a smell model is fitted.

    Attributes:
        folds: Folds of the grouped cross-validation of the report (>= 2).
        calibration_folds: Folds of the Platt calibration inside a fit (>= 2).
        regularisation: Inverse regularisation strength ``C`` of the logistic fit.
        floor: Readings below this are clipped before the logarithm (> 0).
        novelty_margin: The unknown threshold is this times the largest ``D²`` of
            a training reading (>= 1).
        ridge: Added to each class covariance's diagonal before inverting (> 0).
        bins: Reliability bins over [0, 1] (>= 1).
        undecided: The model's band around 0.5 in which a degree is unknown
            (``SmellModel.undecided``, in [0, 0.5)).

    Raises:
        ValueError: On a value outside its range.
    """

    folds: int = 5
    calibration_folds: int = 5
    regularisation: float = 1.0
    floor: float = 1e-3
    novelty_margin: float = 1.2
    ridge: float = 1e-6
    bins: int = 10
    undecided: float = 0.0

    def __post_init__(self) -> None:
        if self.folds < 2 or self.calibration_folds < 2 or self.bins < 1:
            raise ValueError("need folds >= 2, calibration_folds >= 2 and bins >= 1")
        if not (self.regularisation > 0 and self.floor > 0 and self.ridge > 0):
            raise ValueError("regularisation, floor and ridge must be > 0")
        if not self.novelty_margin >= 1.0:
            raise ValueError(f"novelty_margin must be >= 1, got {self.novelty_margin}")
        if not 0.0 <= self.undecided < 0.5:
            raise ValueError(f"undecided must be in [0, 0.5), got {self.undecided}")


@dataclass(frozen=True, slots=True)
class ReliabilityBin:
    """Predicted against observed frequency in one probability bin.

    Attributes:
        low: Lower edge of the bin.
        high: Upper edge.
        count: Held-out readings whose prediction fell in the bin.
        predicted: Their mean predicted probability (NaN if empty).
        observed: The fraction of them that truly were positive (NaN if empty).
    """

    low: float
    high: float
    count: int
    predicted: float
    observed: float


def brier(p: np.ndarray, y: np.ndarray) -> float:
    """Return the Brier score, the mean of ``(p - y)²`` (0 is perfect).

    >>> brier(np.array([1.0, 0.5]), np.array([1, 0]))
    0.125
    """
    p, y = np.asarray(p, dtype=float), np.asarray(y, dtype=float)
    return float(np.mean((p - y) ** 2))


def reliability(p: np.ndarray, y: np.ndarray, bins: int) -> tuple[ReliabilityBin, ...]:
    """Return the reliability diagram of predictions ``p`` of outcomes ``y``.

    >>> [b.count for b in reliability(np.array([0.1, 0.15, 0.9]), np.array([0, 1, 1]), 2)]
    [2, 1]
    """
    p, y = np.asarray(p, dtype=float), np.asarray(y, dtype=float)
    edges = np.linspace(0.0, 1.0, bins + 1)
    which = np.clip(np.searchsorted(edges, p, side="right") - 1, 0, bins - 1)
    out = []
    for k in range(bins):
        inside = which == k
        n = int(inside.sum())
        out.append(
            ReliabilityBin(
                float(edges[k]),
                float(edges[k + 1]),
                n,
                float(p[inside].mean()) if n else math.nan,
                float(y[inside].mean()) if n else math.nan,
            )
        )
    return tuple(out)


def calibration_error(bins: Sequence[ReliabilityBin]) -> float:
    """Return the expected calibration error, Σ (n_k / n) |predicted_k - observed_k|.

    >>> calibration_error([ReliabilityBin(0, 1, 2, 0.5, 0.25)])
    0.25
    """
    total = sum(b.count for b in bins)
    if total == 0:
        return math.nan
    return float(
        sum(b.count * abs(b.predicted - b.observed) for b in bins if b.count) / total
    )


@dataclass(frozen=True, slots=True)
class StratumFigures:
    """The held-out figures of the readings of one stratum (one sensor condition).

    Attributes:
        stratum: The stratum's value (e.g. the noise scale).
        readings: Its held-out readings.
        accuracy: Accuracy at 0.5 on those the models knew (NaN if none).
        brier: Brier score, same readings (NaN if none).
        calibration_error: Expected calibration error, same readings.
        unknown: Fraction of its readings the models called unknown.
    """

    stratum: float | int | str
    readings: int
    accuracy: float
    brier: float
    calibration_error: float
    unknown: float


def held_out_figures(
    stratum: float | int | str,
    p: np.ndarray,
    y: np.ndarray,
    known: np.ndarray,
    bins: int,
) -> StratumFigures:
    """Return the figures of held-out predictions ``p`` of outcomes ``y``.

    Only the readings marked ``known`` count for accuracy and calibration.

    >>> f = held_out_figures(1.0, np.array([0.9, 0.2, 0.5]), np.array([1, 0, 1]),
    ...                      np.array([True, True, False]), 10)
    >>> f.accuracy, round(f.brier, 3), round(f.unknown, 3)
    (1.0, 0.025, 0.333)
    """
    p, y = np.asarray(p, dtype=float), np.asarray(y, dtype=float)
    known = np.asarray(known, dtype=bool)
    return StratumFigures(
        stratum=stratum,
        readings=len(y),
        accuracy=_mean((p[known] >= 0.5) == (y[known] == 1)),
        brier=_mean((p[known] - y[known]) ** 2),
        calibration_error=calibration_error(reliability(p[known], y[known], bins)),
        unknown=float(1.0 - known.mean()) if len(y) else math.nan,
    )


@dataclass(frozen=True, slots=True)
class TrainingReport:
    """What grouped cross-validation measured.

    Attributes:
        readings: Readings used.
        groups: Distinct groups (sensor units).
        folds: Folds of the cross-validation.
        accuracy: Held-out accuracy at 0.5, on the readings the models knew
            (NaN if they knew none).
        brier: Held-out Brier score, same readings (NaN if none).
        calibration_error: Expected calibration error of the reliability bins.
        reliability: The reliability bins.
        unknown: Fraction of held-out readings the models called unknown.
        positive_rate: Fraction of positive labels.
        strata: The same figures per stratum, in sorted order (empty when no
            strata were given).
    """

    readings: int
    groups: int
    folds: int
    accuracy: float
    brier: float
    calibration_error: float
    reliability: tuple[ReliabilityBin, ...]
    unknown: float
    positive_rate: float
    strata: tuple[StratumFigures, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """Return the report as plain data (NaN, nothing measured, as None)."""
        plain = asdict(self)
        data = {
            k: _plain(v) for k, v in plain.items() if k not in ("reliability", "strata")
        }
        for key in ("reliability", "strata"):
            data[key] = [{k: _plain(v) for k, v in b.items()} for b in plain[key]]
        return data


def _plain(value: Any) -> Any:
    """Return ``value`` with a NaN float as None (JSON has no NaN)."""
    return None if isinstance(value, float) and math.isnan(value) else value


def _mean(values: np.ndarray) -> float:
    """Return the mean, NaN for no values (every held-out reading was unknown)."""
    return float(np.mean(values)) if np.size(values) else math.nan


def _targets(labels: np.ndarray, positive: str) -> np.ndarray:
    labels = np.asarray(labels)
    classes = set(labels.tolist())
    if positive not in classes or len(classes) != 2:
        raise ValueError(
            f"need readings of exactly two classes including {positive!r}, "
            f"got {sorted(classes)}"
        )
    return (labels == positive).astype(int)


def fit(
    readings: np.ndarray,
    labels: np.ndarray,
    channels: Sequence[str],
    positive: str,
    config: TrainingConfig = TrainingConfig(),
    training: Mapping[str, Any] | None = None,
    background: np.ndarray | None = None,
) -> SmellModel:
    """Fit a calibrated smell model on labelled readings.

    Args:
        readings: (n, C) raw readings.
        labels: (n,) class labels, two distinct values.
        channels: The attribute of each column.
        positive: The label whose probability the logistic models.
        config: Fitting parameters.
        training: Provenance to store in the model.
        background: (m, C) raw readings of clean air (nothing to smell) for the
            model's nothing-to-smell gate; None fits no such gate.

    Raises:
        ValueError: On mismatched shapes, labels that are not two classes, or
            fewer than two background readings.
    """
    from sklearn.calibration import CalibratedClassifierCV
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    z = np.asarray(readings, dtype=float)
    if z.ndim != 2 or z.shape[1] != len(channels) or len(z) != len(labels):
        raise ValueError(
            f"need ({len(labels)}, {len(channels)}) readings, got {z.shape}"
        )
    y = _targets(labels, positive)
    (negative,) = sorted(set(np.asarray(labels).tolist()) - {positive})
    x = features(z, config.floor)
    pipeline = make_pipeline(
        StandardScaler(), LogisticRegression(C=config.regularisation)
    )
    calibrated = CalibratedClassifierCV(
        pipeline, method="sigmoid", cv=config.calibration_folds, ensemble=False
    )
    calibrated.fit(x, y)
    (fitted,) = calibrated.calibrated_classifiers_
    scaler, logistic = fitted.estimator[0], fitted.estimator[-1]
    (platt,) = fitted.calibrators
    standard = (x - scaler.mean_) / scaler.scale_
    means, precisions = [], []
    for k in (0, 1):
        mean, precision = _gaussian(standard[y == k], config.ridge)
        means.append(mean)
        precisions.append(precision)
    air: tuple[np.ndarray, np.ndarray] | tuple[None, None] = (None, None)
    if background is not None:
        b = np.asarray(background, dtype=float)
        if b.ndim != 2 or b.shape[1] != len(channels) or len(b) < 2:
            raise ValueError(
                f"need (m >= 2, {len(channels)}) background readings, got {b.shape}"
            )
        standard_air = (features(b, config.floor) - scaler.mean_) / scaler.scale_
        air = _gaussian(standard_air, config.ridge)
    model = SmellModel(
        channels=tuple(channels),
        classes=(negative, positive),
        floor=config.floor,
        mean=scaler.mean_,
        scale=scaler.scale_,
        coef=logistic.coef_[0],
        intercept=float(logistic.intercept_[0]),
        calibration=(float(platt.a_), float(platt.b_)),
        class_means=np.array(means),
        class_precisions=np.array(precisions),
        threshold=1.0,  # replaced below, once D² of the training readings is known
        training=dict(training or {}),
        background_mean=air[0],
        background_precision=air[1],
        undecided=config.undecided,
    )
    largest = float(model.novelty(z).max())
    return _with_threshold(model, config.novelty_margin * largest)


def _gaussian(rows: np.ndarray, ridge: float) -> tuple[np.ndarray, np.ndarray]:
    """Return the mean and precision ``Λ = (Σ + ridge I)⁻¹`` of standardised rows."""
    cov = np.atleast_2d(np.cov(rows, rowvar=False)) + ridge * np.eye(rows.shape[1])
    return rows.mean(axis=0), np.linalg.inv(cov)


def _with_threshold(model: SmellModel, threshold: float) -> SmellModel:
    return SmellModel(
        model.channels,
        model.classes,
        model.floor,
        model.mean,
        model.scale,
        model.coef,
        model.intercept,
        model.calibration,
        model.class_means,
        model.class_precisions,
        threshold,
        model.training,
        model.background_mean,
        model.background_precision,
        model.undecided,
        model.comparison_margin,
    )


def cross_validate(
    readings: np.ndarray,
    labels: np.ndarray,
    groups: np.ndarray,
    channels: Sequence[str],
    positive: str,
    config: TrainingConfig = TrainingConfig(),
    strata: np.ndarray | None = None,
    background: np.ndarray | None = None,
) -> TrainingReport:
    """Measure the fit by grouped cross-validation (no group in two folds).

    Args:
        readings: (n, C) raw readings.
        labels: (n,) class labels.
        groups: (n,) the group (sensor unit) of each reading.
        channels: The attribute of each column.
        positive: The label whose probability the logistic models.
        config: Fitting parameters.
        strata: (n,) the sensor condition of each reading (such as its noise
            scale), to report the held-out figures of each; None reports none.
        background: Clean-air readings for every fold's nothing-to-smell gate
            (:func:`fit`), or None.

    Raises:
        ValueError: With fewer groups than folds, or as :func:`fit`.
    """
    from sklearn.model_selection import GroupKFold

    z = np.asarray(readings, dtype=float)
    y = _targets(labels, positive)
    groups = np.asarray(groups)
    if len(set(groups.tolist())) < config.folds:
        raise ValueError(
            f"need at least {config.folds} groups for {config.folds} folds"
        )
    p = np.empty(len(y))
    known = np.empty(len(y), dtype=bool)
    for train, test in GroupKFold(config.folds).split(z, y, groups):
        model = fit(
            z[train],
            np.asarray(labels)[train],
            channels,
            positive,
            config,
            background=background,
        )
        p[test] = model.probability(z[test])
        known[test] = model.known(z[test])
    bins = reliability(p[known], y[known], config.bins)
    return TrainingReport(
        readings=len(y),
        groups=len(set(groups.tolist())),
        folds=config.folds,
        accuracy=_mean((p[known] >= 0.5) == (y[known] == 1)),
        brier=_mean((p[known] - y[known]) ** 2),
        calibration_error=calibration_error(bins),
        reliability=bins,
        unknown=float(1.0 - known.mean()),
        positive_rate=float(y.mean()),
        strata=_strata(strata, p, y, known, config.bins),
    )


def _strata(
    strata: np.ndarray | None,
    p: np.ndarray,
    y: np.ndarray,
    known: np.ndarray,
    bins: int,
) -> tuple[StratumFigures, ...]:
    """Return the held-out figures of each stratum, in sorted order."""
    if strata is None:
        return ()
    strata = np.asarray(strata)
    if strata.shape != y.shape:
        raise ValueError(f"need one stratum per reading, got {strata.shape}")
    out = []
    for value in sorted(set(strata.tolist())):
        s = strata == value
        out.append(held_out_figures(value, p[s], y[s], known[s], bins))
    return tuple(out)


def train(
    readings: np.ndarray,
    labels: np.ndarray,
    groups: np.ndarray,
    channels: Sequence[str],
    positive: str,
    config: TrainingConfig = TrainingConfig(),
    provenance: Mapping[str, Any] | None = None,
    strata: np.ndarray | None = None,
    background: np.ndarray | None = None,
) -> tuple[SmellModel, TrainingReport]:
    """Cross-validate, then fit on every reading; the model carries the report.

    ``strata`` (one sensor condition per reading, or None) is passed to
    :func:`cross_validate` for the per-stratum figures; ``background`` (clean-air
    readings, or None) to every fit for its nothing-to-smell gate.

    Returns:
        The model fitted on all readings (its ``training`` holds ``provenance``,
        the config and the report) and the report.
    """
    report = cross_validate(
        readings, labels, groups, channels, positive, config, strata, background
    )
    training = {
        **dict(provenance or {}),
        "config": asdict(config),
        "report": report.to_json(),
    }
    model = fit(readings, labels, channels, positive, config, training, background)
    return model, report


@dataclass(frozen=True, slots=True)
class ComparisonFigures:
    """The comparison margin and how it splits same-unit pairs of mean degrees.

    Attributes:
        margin: The margin: the ``quantile`` of same-odour differences.
        per_mean: Readings of each mean (one placement of the nose).
        quantile: The quantile of same-odour differences taken as the margin.
        same_pairs: Same-unit pairs of means of the same odour.
        same_exceed: Fraction of them whose difference exceeds the margin.
        different_pairs: Same-unit pairs of a positive and a negative mean.
        separated: Fraction of those the positive one beats by more than it.
        reversed: Fraction the negative one beats by more than it (a wrong pick).
    """

    margin: float
    per_mean: int
    quantile: float
    same_pairs: int
    same_exceed: float
    different_pairs: int
    separated: float
    reversed: float


def _chunk_means(values: np.ndarray, size: int) -> list[float]:
    """Return the means of the evidence (not NaN) in consecutive chunks of ``size``.

    The rest after the last whole chunk is dropped, and so is a chunk with no
    evidence.

    >>> _chunk_means(np.array([0.1, 0.3, np.nan, 0.7, np.nan, np.nan, 0.9]), 2)
    [0.2, 0.7]
    """
    whole = len(values) // size * size
    chunks = values[:whole].reshape(-1, size)
    kept = chunks[~np.all(np.isnan(chunks), axis=1)]
    return [float(v) for v in np.nanmean(kept, axis=1)] if len(kept) else []


def comparison_margin(
    degrees: np.ndarray,
    labels: np.ndarray,
    groups: np.ndarray,
    positive: str,
    per_mean: int = 3,
    quantile: float = 0.995,
    margin: float | None = None,
) -> ComparisonFigures:
    """Set the margin by which one mean degree must beat another's, same sensor unit.

    Per group (one sensor unit) and label, the degrees are cut, in the order
    given, in consecutive chunks of ``per_mean`` (the readings of one placement
    of the nose), and each chunk's evidence (not NaN) averaged. Pairs of means
    of the same label in the same group are what two objects of one odour
    smelled by one unit look like: the margin is the ``quantile`` of their
    absolute differences, so that such a pair almost never exceeds it.
    Pairs of a positive and a negative mean of one group say how often the
    margin separates two different odours, and how often the wrong way round.

    Args:
        degrees: (n,) P(positive) of each reading, or what the means are taken
            of (the smell model compares log-odds, ``anchoring.smell.log_odds``),
            NaN where it is no evidence.
        labels: (n,) the true label of each reading.
        groups: (n,) the sensor unit of each reading.
        positive: The label whose probability the degrees are.
        per_mean: Readings per mean (>= 1).
        quantile: In (0, 1].
        margin: The margin to measure instead of the quantile's (None: set it).

    Raises:
        ValueError: On mismatched lengths, a bad ``per_mean`` or ``quantile``,
            or no same-odour pair.

    >>> d = np.array([0.9, 0.8, 0.2, 0.1, 0.85, 0.85, 0.15, np.nan])
    >>> y = np.array(["c", "c", "k", "k"] * 2)
    >>> f = comparison_margin(d, y, np.zeros(8), "c", per_mean=2, quantile=1.0)
    >>> round(f.margin, 3), f.same_pairs, f.different_pairs, f.separated
    (0.0, 2, 4, 1.0)
    """
    degrees = np.asarray(degrees, dtype=float)
    labels, groups = np.asarray(labels), np.asarray(groups)
    if not len(degrees) == len(labels) == len(groups):
        raise ValueError("need one label and one group per degree")
    if per_mean < 1 or not 0.0 < quantile <= 1.0:
        raise ValueError(
            f"need per_mean >= 1 and quantile in (0, 1], got {per_mean}, {quantile}"
        )
    same: list[float] = []
    different: list[float] = []
    for group in sorted(set(groups.tolist())):
        means: dict[bool, list[float]] = {}
        for is_positive in (True, False):
            rows = (groups == group) & ((labels == positive) == is_positive)
            means[is_positive] = _chunk_means(degrees[rows], per_mean)
        for chunk in means.values():
            same += [abs(a - b) for i, a in enumerate(chunk) for b in chunk[i + 1 :]]
        different += [a - b for a in means[True] for b in means[False]]
    if not same:
        raise ValueError("no two means of one odour in one group: no margin")
    if margin is None:
        margin = float(np.quantile(same, quantile, method="higher"))
    gaps = np.array(different)
    return ComparisonFigures(
        margin=margin,
        per_mean=per_mean,
        quantile=quantile,
        same_pairs=len(same),
        same_exceed=float(np.mean(np.array(same) > margin)),
        different_pairs=len(different),
        separated=float(np.mean(gaps > margin)) if len(gaps) else math.nan,
        reversed=float(np.mean(gaps < -margin)) if len(gaps) else math.nan,
    )
