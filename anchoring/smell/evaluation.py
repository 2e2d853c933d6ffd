"""Measure a smell model on sensor units it has not seen, and train it.

:func:`cross_validate` is grouped: the readings of one group (one sensor unit,
i.e. one world with its own drift) are never split between the training and the
held-out folds, so the figures say how the model does on a nose it has not seen.
The :class:`TrainingReport` gives the accuracy, the Brier score and reliability
bins on the held-out readings the model knows, and how many held-out readings it
called unknown; given strata (the sensor condition of each reading, such as its
noise scale), the same figures for each stratum. :func:`train` cross-validates,
then fits on every reading and stores the report in the model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from anchoring.smell.fit import TrainingConfig, binary_targets, fit
from anchoring.smell.model import SmellModel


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
    y = binary_targets(labels, positive)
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
