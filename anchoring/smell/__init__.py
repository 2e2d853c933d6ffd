"""The learned smell grounding: a smell predicate's degree is a calibrated probability.

Modules:

* :mod:`~anchoring.smell.model`: :class:`SmellModel`, the fitted classifier with its
  novelty, nothing-to-smell and undecided gates; :func:`log_odds`.
* :mod:`~anchoring.smell.membership`: :class:`SmellMembership`, the model's P(label) as
  a predicate membership, NaN where it is unknown.
* :mod:`~anchoring.smell.file`: the model's JSON file (:func:`save_model`,
  :func:`load_model`, :class:`SmellModelError`).
* :mod:`~anchoring.smell.fit`: fitting a model with scikit-learn (imported only there).
* :mod:`~anchoring.smell.evaluation`: grouped cross-validation, its scores and report,
  and :func:`~anchoring.smell.evaluation.train`.
* :mod:`~anchoring.smell.comparison`: the margin by which one object's mean must beat
  another's, both smelled by one unit.

This package re-exports the names of the model, its membership and its file;
``anchoring.smell_training`` those of fitting, evaluation and comparison.
"""

from anchoring.smell.file import (
    FORMAT,
    VERSION,
    SmellModelError,
    from_json,
    load_model,
    save_model,
    to_json,
)
from anchoring.smell.membership import SmellMembership
from anchoring.smell.model import LOG_ODDS_CLIP, SmellModel, features, log_odds

__all__ = [
    "FORMAT",
    "LOG_ODDS_CLIP",
    "VERSION",
    "SmellMembership",
    "SmellModel",
    "SmellModelError",
    "features",
    "from_json",
    "load_model",
    "log_odds",
    "save_model",
    "to_json",
]
