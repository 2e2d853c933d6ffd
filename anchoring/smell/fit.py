"""Fit a :class:`~anchoring.smell.model.SmellModel` on labelled readings, with scikit-learn.

Pure: readings and labels in, a model out; nothing is read or written. The
classifier is scikit-learn's logistic regression on standardised log readings,
calibrated by Platt scaling on cross-validated decisions
(``CalibratedClassifierCV(method="sigmoid", ensemble=False)``); its fitted numbers
are copied into a :class:`SmellModel`, which computes the same probabilities in
numpy (the tests compare the two). scikit-learn is imported only when a fit runs.
The fit draws no random numbers, so the same readings give the same model.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from anchoring.smell.model import SmellModel, features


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


def binary_targets(labels: np.ndarray, positive: str) -> np.ndarray:
    """Return 1 where a label is ``positive``, 0 where it is the other class.

    Raises:
        ValueError: Unless the labels are of exactly two classes, one ``positive``.

    >>> binary_targets(np.array(["c", "k", "c"]), "c").tolist()
    [1, 0, 1]
    """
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
    y = binary_targets(labels, positive)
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
