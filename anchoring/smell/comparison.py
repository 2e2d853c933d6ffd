"""The comparison margin: how much one mean degree must beat another's, same unit.

Two objects smelled by one sensor unit share its bias, so their mean degrees (or
mean log-odds, :func:`anchoring.smell.model.log_odds`) can be compared where each
alone says little. :func:`comparison_margin` sets the margin from training
readings, so that two objects of one odour almost never differ by more, and says
how often it separates two different odours, and how often the wrong way round.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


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
