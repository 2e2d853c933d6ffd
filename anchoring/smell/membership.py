"""A learned smell predicate's membership: the model's P(label), NaN when unknown.

A :class:`SmellMembership` is registered in a
:class:`~anchoring.predicates.PredicateGrounding` on a vector attribute, like
``Trapezoid`` or ``Gaussian`` on a scalar one; a NaN degree (a reading the model's
gates reject) is an unobserved predicate (:mod:`anchoring.matching`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from anchoring.smell.model import SmellModel


@dataclass(frozen=True, slots=True, eq=False)
class SmellMembership:
    """The membership of a learned smell predicate: P(label), NaN when unknown.

    Attributes:
        model: The fitted model.
        label: The class whose probability is the degree.

    Raises:
        ValueError: If ``label`` is not a class of the model.
    """

    model: SmellModel
    label: str
    kind: str = field(default="numeric", init=False)

    def __post_init__(self) -> None:
        if self.label not in self.model.classes:
            raise ValueError(
                f"the smell model knows {self.model.classes}, not {self.label!r}"
            )

    @property
    def width(self) -> int:
        """Return how many channels a reading must have."""
        return len(self.model.channels)

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """Return the degree of each (n, C) reading, NaN where it is unknown."""
        return self.model.degrees(values, self.label)

    def evidence(self, values: np.ndarray) -> np.ndarray:
        """Return P(label) of each reading, undecided ones too; NaN where gated."""
        return self.model.evidence(values, self.label)

    def clean_air(self, values: np.ndarray) -> np.ndarray:
        """Return True where a reading smells of nothing (nearer clean air)."""
        return self.model.clean_air(values)

    @property
    def undecided(self) -> float:
        """Return the half-width of the band around 0.5 where a degree is unknown."""
        return self.model.undecided

    @property
    def margin(self) -> float | None:
        """Return the model's comparison margin (None: it was fitted without one)."""
        return self.model.comparison_margin
