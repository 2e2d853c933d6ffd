"""Training a smell model: fitting, evaluation and the comparison margin, one import.

The names of :mod:`anchoring.smell.fit` (:class:`TrainingConfig`, :func:`fit`),
:mod:`anchoring.smell.evaluation` (:func:`cross_validate`, :func:`train`, the report
and its scores) and :mod:`anchoring.smell.comparison` (:func:`comparison_margin`), where
the coffee scenario's trainer imports them. scikit-learn is imported only when a fit
runs.
"""

from anchoring.smell.comparison import ComparisonFigures, comparison_margin
from anchoring.smell.evaluation import (
    ReliabilityBin,
    StratumFigures,
    TrainingReport,
    brier,
    calibration_error,
    cross_validate,
    held_out_figures,
    reliability,
    train,
)
from anchoring.smell.fit import TrainingConfig, fit

__all__ = [
    "ComparisonFigures",
    "ReliabilityBin",
    "StratumFigures",
    "TrainingConfig",
    "TrainingReport",
    "brier",
    "calibration_error",
    "comparison_margin",
    "cross_validate",
    "fit",
    "held_out_figures",
    "reliability",
    "train",
]
