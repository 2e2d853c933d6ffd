"""The learned smell grounding: a smell predicate's degree is a calibrated probability.

Modules:

* :mod:`~anchoring.smell.model`: :class:`SmellModel`, the fitted classifier with its
  novelty, nothing-to-smell and undecided gates; :func:`log_odds`.
* :mod:`~anchoring.smell.membership`: :class:`SmellMembership`, the model's P(label) as
  a predicate membership, NaN where it is unknown.
* :mod:`~anchoring.smell.file`: the model's JSON file (:func:`save_model`,
  :func:`load_model`, :class:`SmellModelError`).

This package re-exports their names; :mod:`anchoring.smell_training` fits and measures
models with scikit-learn.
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
