"""The smell model: a fitted, calibrated binary classifier with its gates.

Seed 001 (Section 5.2): for the electronic nose "there is no well-established
numerical model of the sensor", so the grounding of smell predicates "has to be
learned rather than given a priori". A :class:`SmellModel` is a fitted binary
classifier over a nose's reading vector, kept as plain parameters:

* features: ``x = ln max(z, floor)`` per channel (MOX responses are power laws, so
  a change of concentration is close to a shift in log space), standardised,
  ``x̃ = (x - mean) / scale``;
* decision: ``f = w · x̃ + w₀`` (logistic regression);
* calibration (Platt): ``P(positive) = 1 / (1 + exp(a f + b))``, the other class
  gets ``1 - P``;
* novelty: ``D² = min_k (x̃ - μ_k)ᵀ Λ_k (x̃ - μ_k)``, the Mahalanobis distance to
  the nearer class of the training readings (``Λ_k`` the inverse of class k's
  covariance). A reading with ``D²`` above the model's threshold is unlike every
  training reading: its degree is *unknown* (NaN, which matching reports as an
  unobserved predicate, :mod:`anchoring.matching`), never a confident number;
* nothing to smell (optional): ``D²_0 = (x̃ - μ_0)ᵀ Λ_0 (x̃ - μ_0)`` to the
  Gaussian fit of readings of clean air; a reading nearer clean air than either
  class (``D²_0 < D²``) smells of neither, and is unknown too. A noisy nose's
  readings of a drink spread far from the class means, so a threshold wide enough
  to admit them would admit clean air on its own;
* comparison (optional): a margin in log-odds, ``ln(P / (1 - P))`` of each
  degree clipped to ``[LOG_ODDS_CLIP, 1 - LOG_ODDS_CLIP]`` (:func:`log_odds`),
  by which one object's mean must beat another's for two objects smelled by one
  unit to be told apart. The calibrated probability saturates near 0 and 1,
  just where a biased unit's readings sit (a mean of 0.13 against 0.00 is a
  small difference of probabilities and a large one of log-odds); the clip
  keeps one extreme reading from carrying a mean;
* undecided (optional): a degree within ``undecided`` of 0.5 (``|P - 0.5| <
  undecided``) is unknown too. The probability is calibrated over the sensor
  conditions the model was trained in, so a noisy unit's reading of the wrong cup
  can hover near 0.5 (0.6, 0.7, 0.55...); a consumer that thresholds each degree
  at 0.5 would read "coffee" in a run of them. Such a reading is reported as one
  the nose cannot judge.

The model's file is :mod:`anchoring.smell.file`; its membership in a predicate
grounding is :mod:`anchoring.smell.membership`; it is fitted by
:mod:`anchoring.smell.fit`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

#: Degrees are clipped to ``[LOG_ODDS_CLIP, 1 - LOG_ODDS_CLIP]`` before their
#: log-odds are taken (so a log-odds lies within about ±9.2): a calibrated
#: probability is not trusted to finer than one in ten thousand.
LOG_ODDS_CLIP = 1e-4


def features(readings: np.ndarray, floor: float) -> np.ndarray:
    """Return ``ln max(z, floor)`` of every reading.

    >>> features(np.array([[1.0, 0.0]]), 0.5).round(4).tolist()
    [[0.0, -0.6931]]
    """
    return np.log(np.maximum(np.asarray(readings, dtype=float), floor))


def log_odds(degrees: np.ndarray, clip: float = LOG_ODDS_CLIP) -> np.ndarray:
    """Return ``ln(p / (1 - p))`` of each degree clipped to ``[clip, 1 - clip]``.

    NaN stays NaN.

    >>> log_odds(np.array([0.5, 0.9, 0.0, np.nan])).round(3).tolist()
    [0.0, 2.197, -9.21, nan]
    """
    p = np.clip(np.asarray(degrees, dtype=float), clip, 1.0 - clip)
    return np.log(p) - np.log1p(-p)


def _expit(t: np.ndarray) -> np.ndarray:
    """Return 1 / (1 + exp(-t)) without overflow."""
    out = np.empty_like(t)
    positive = t >= 0
    out[positive] = 1.0 / (1.0 + np.exp(-t[positive]))
    e = np.exp(t[~positive])
    out[~positive] = e / (1.0 + e)
    return out


@dataclass(frozen=True, slots=True, eq=False)
class SmellModel:
    """A fitted, calibrated binary classifier with a novelty gate.

    Attributes:
        channels: The feature layout: the attribute name of each input column.
        classes: ``(negative, positive)`` class labels.
        floor: Readings below this are taken as it before the logarithm.
        mean: (C,) feature means (standardisation).
        scale: (C,) feature deviations (> 0).
        coef: (C,) logistic weights ``w`` on the standardised features.
        intercept: Logistic intercept ``w₀``.
        calibration: Platt parameters ``(a, b)``.
        class_means: (2, C) standardised feature mean of each class.
        class_precisions: (2, C, C) inverse covariance of each class.
        threshold: Largest ``D²`` of a reading the model knows (> 0).
        training: How the model was made and what it measured (informational).
        background_mean: (C,) standardised feature mean of clean-air readings,
            or None (no nothing-to-smell gate).
        background_precision: (C, C) inverse covariance of those readings, or
            None; given together with ``background_mean``.
        undecided: Half-width of the band around 0.5 in which a degree is
            unknown (0: none; < 0.5).
        comparison_margin: How much one object's mean log-odds (:func:`log_odds`
            of its degrees) must beat another's, both smelled by the same unit,
            for the comparison to tell them apart (the unit's bias is common to
            both), or None (no comparison). Set from training readings:
            same-odour pairs of means almost never differ by more
            (:func:`anchoring.smell.comparison.comparison_margin`).

    Raises:
        ValueError: If the parameters' shapes disagree with the layout, a value is
            not finite, a scale is not positive, the classes are not two names
            or only one of the background's two parameters is given.
    """

    channels: tuple[str, ...]
    classes: tuple[str, str]
    floor: float
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float
    calibration: tuple[float, float]
    class_means: np.ndarray
    class_precisions: np.ndarray
    threshold: float
    training: Mapping[str, Any] = field(default_factory=dict)
    background_mean: np.ndarray | None = None
    background_precision: np.ndarray | None = None
    undecided: float = 0.0
    comparison_margin: float | None = None

    def __post_init__(self) -> None:
        c = len(self.channels)
        if c < 1 or len(set(self.channels)) != c:
            raise ValueError(f"channels must be distinct names, got {self.channels}")
        if len(self.classes) != 2 or len(set(self.classes)) != 2:
            raise ValueError(f"classes must be two distinct labels: {self.classes}")
        shapes: dict[str, tuple[np.ndarray | None, tuple[int, ...]]] = {
            "mean": (self.mean, (c,)),
            "scale": (self.scale, (c,)),
            "coef": (self.coef, (c,)),
            "class_means": (self.class_means, (2, c)),
            "class_precisions": (self.class_precisions, (2, c, c)),
        }
        if (self.background_mean is None) != (self.background_precision is None):
            raise ValueError("background_mean and background_precision go together")
        if self.background_mean is not None:
            shapes["background_mean"] = (self.background_mean, (c,))
            shapes["background_precision"] = (self.background_precision, (c, c))
        for name, (value, shape) in shapes.items():
            array = np.asarray(value, dtype=float)
            if array.shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
            if not np.all(np.isfinite(array)):
                raise ValueError(f"{name} is not finite")
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        scalars = (self.floor, self.intercept, *self.calibration, self.threshold)
        if len(self.calibration) != 2 or not all(map(math.isfinite, scalars)):
            raise ValueError("floor, intercept, calibration (a, b), threshold: finite")
        if self.floor <= 0.0 or self.threshold <= 0.0 or np.any(self.scale <= 0.0):
            raise ValueError("floor, threshold and every scale must be > 0")
        if not 0.0 <= self.undecided < 0.5:
            raise ValueError(f"undecided must be in [0, 0.5), got {self.undecided}")
        margin = self.comparison_margin
        if margin is not None and not (math.isfinite(margin) and margin > 0.0):
            raise ValueError(f"comparison_margin must be finite and > 0, got {margin}")
        object.__setattr__(self, "training", MappingProxyType(dict(self.training)))

    def standardised(self, readings: np.ndarray) -> np.ndarray:
        """Return ``x̃ = (ln max(z, floor) - mean) / scale`` of (n, C) readings.

        Raises:
            ValueError: If the readings do not have one column per channel.
        """
        z = np.asarray(readings, dtype=float)
        if z.ndim != 2 or z.shape[1] != len(self.channels):
            raise ValueError(
                f"the smell model reads {len(self.channels)} channels, "
                f"got readings of shape {z.shape}"
            )
        return (features(z, self.floor) - self.mean) / self.scale

    def probability(self, readings: np.ndarray) -> np.ndarray:
        """Return the calibrated P(positive class) of each reading."""
        f = self.standardised(readings) @ self.coef + self.intercept  # f = w·x̃ + w₀
        a, b = self.calibration
        return _expit(-(a * f + b))  # P = 1 / (1 + exp(a f + b))

    def novelty(self, readings: np.ndarray) -> np.ndarray:
        """Return ``D²``, the Mahalanobis distance² to the nearer training class."""
        x = self.standardised(readings)
        delta = x[:, None, :] - self.class_means[None, :, :]  # (n, 2, C)
        # D²_k = δ_kᵀ Λ_k δ_k
        d2 = np.einsum("nki,kij,nkj->nk", delta, self.class_precisions, delta)
        return np.min(d2, axis=1)

    def background(self, readings: np.ndarray) -> np.ndarray:
        """Return ``D²_0``, the Mahalanobis distance² to clean air (inf: no gate)."""
        if self.background_mean is None or self.background_precision is None:
            return np.full(len(np.atleast_2d(readings)), np.inf)
        delta = self.standardised(readings) - self.background_mean
        return np.einsum("ni,ij,nj->n", delta, self.background_precision, delta)

    def known(self, readings: np.ndarray) -> np.ndarray:
        """Return True where a reading is like the training readings of a class.

        That is ``D² <= threshold`` and, with a background, ``D² <= D²_0``.
        """
        d2 = self.novelty(readings)
        return (d2 <= self.threshold) & (d2 <= self.background(readings))

    def clean_air(self, readings: np.ndarray) -> np.ndarray:
        """Return True where a reading is nearer clean air than either class.

        That is ``D²_0 < D²``: nothing to smell there (always False without a
        background). A novel reading that is not clean air is unlike anything.
        """
        return self.background(readings) < self.novelty(readings)

    def evidence(self, readings: np.ndarray, label: str) -> np.ndarray:
        """Return P(label) per reading, NaN where novel or nearer clean air.

        Unlike :meth:`degrees`, a degree inside the undecided band is kept: such a
        reading judges nothing on its own, but it is still a measurement of the
        odour (the mean of several is evidence). A reading either gate rejects is
        no evidence at all.

        Raises:
            ValueError: If ``label`` is not one of the model's classes.
        """
        if label not in self.classes:
            raise ValueError(f"the smell model knows {self.classes}, not {label!r}")
        p = self.probability(readings)
        if label == self.classes[0]:
            p = 1.0 - p
        return np.where(self.known(readings), p, np.nan)

    def degrees(self, readings: np.ndarray, label: str) -> np.ndarray:
        """Return P(label) per reading, NaN (unknown) where novel or undecided.

        Raises:
            ValueError: If ``label`` is not one of the model's classes.
        """
        p = self.evidence(readings, label)
        with np.errstate(invalid="ignore"):
            decided = np.abs(p - 0.5) >= self.undecided
        return np.where(decided, p, np.nan)
