"""Carry hypotheses from one perception cycle to the next.

Percept ids are valid only within their cycle, so hypotheses built from one image
must be matched to the next image's percepts before its evidence can apply. A
candidate and a new percept are the same object when their positions agree: the
squared Mahalanobis distance d² = yᵀ (R_old + R_new + Q)⁻¹ y lies inside a χ²
gate (Q = ``moved_std``² I for what the robot's own motion blurs). The pairing is
one-to-one, of least total d² (``scipy.optimize.linear_sum_assignment``).

A paired candidate takes the new percept, and the degrees that percept observes
replace the old ones (:func:`anchoring.hypotheses.rematch`), so a candidate whose
new view contradicts the description is pruned. A candidate seen nowhere is kept
as it was: with misses and occlusions, not seeing an object is no evidence that it
is not the referent. A new percept that pairs with no candidate and matches well
enough becomes a further candidate (:meth:`Hypotheses.extended`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from anchoring.hypotheses import Hypotheses, Hypothesis, rematch
from anchoring.kalman import gate_threshold
from anchoring.matching import match
from anchoring.percept import POSITION, Percept, check_unique_ids
from anchoring.predicates import Grounding

#: d² of a pair outside the gate: large but finite, so the solver always succeeds.
_OUTSIDE = 1e12


def follow(
    held: Hypotheses,
    percepts: Sequence[Percept],
    grounding: Grounding,
    *,
    position: str = POSITION,
    gate_probability: float = 0.99,
    moved_std: float = 0.0,
    default_std: float = 0.05,
) -> Hypotheses:
    """Return the hypotheses carried onto a new cycle's percepts.

    Args:
        held: The hypotheses of an earlier cycle.
        percepts: The new cycle's percepts (of the symbol's class).
        grounding: The predicate grounding relation g.
        position: Name of the spatial attribute.
        gate_probability: Probability that the gate keeps the object's percept.
        moved_std: Per-axis std (m) the robot's motion adds between the cycles.
        default_std: Per-axis std (m) of a position that has no covariance.

    Returns:
        The hypotheses: paired candidates on their new percepts with merged
        degrees, unseen ones unchanged, unpaired good matches added.

    Raises:
        ValueError: If the gate probability is not in (0, 1) or a std is negative.
        InvalidPerceptError: If two percepts share an id.
        UnknownPredicateError: If the description has an ungrounded predicate.
    """
    if not 0.0 < gate_probability < 1.0:
        raise ValueError(f"gate_probability must be in (0, 1), got {gate_probability}")
    if not (moved_std >= 0.0 and default_std > 0.0):
        raise ValueError("moved_std must be >= 0 and default_std > 0")
    percepts = check_unique_ids(percepts)
    matches = [
        match(held.description, p.attributes, grounding, held.tnorm) for p in percepts
    ]
    gated = _gated(
        held.candidates, percepts, position, moved_std, default_std, gate_probability
    )
    pairs: dict[int, int] = {}  # candidate -> percept
    if gated.size:
        rows, cols = linear_sum_assignment(gated)
        pairs = {
            int(r): int(c)
            for r, c in zip(rows, cols, strict=True)
            if gated[r, c] <= 1.0
        }
    kept: list[Hypothesis] = []
    pruned = set(held.pruned)
    for i, candidate in enumerate(held.candidates):
        j = pairs.get(i)
        if j is None:
            kept.append(candidate)
            continue
        merged = rematch(candidate.match, matches[j].degrees, held.tnorm)
        if merged.possibility < held.min_degree:
            pruned.add(candidate.id)
        else:
            kept.append(replace(candidate, percept=percepts[j], match=merged))
    out = replace(held, candidates=tuple(kept), pruned=frozenset(pruned))
    paired = set(pairs.values())
    fresh = [
        (p, m)
        for j, (p, m) in enumerate(zip(percepts, matches, strict=True))
        if j not in paired and p.id not in out.pruned and p.id not in out.ids
    ]
    return out.extended(fresh)


def _position(
    percept: Percept, name: str, default_std: float
) -> tuple[np.ndarray, np.ndarray] | None:
    value = percept.position(name)
    if value is None:
        return None
    cov = percept.covariances.get(name)
    if cov is None:
        cov = np.eye(value.size) * default_std**2
    return value, np.asarray(cov, dtype=float)


def _gated(
    candidates: Sequence[Hypothesis],
    percepts: Sequence[Percept],
    name: str,
    moved_std: float,
    default_std: float,
    probability: float,
) -> np.ndarray:
    """Return the (candidates, percepts) matrix of d² over the χ² gate (<= 1: inside).

    Pairs without comparable positions get :data:`_OUTSIDE`.
    """
    d2 = np.full((len(candidates), len(percepts)), _OUTSIDE)
    new = [_position(p, name, default_std) for p in percepts]
    for i, candidate in enumerate(candidates):
        old = _position(candidate.percept, name, default_std)
        if old is None:
            continue
        for j, seen in enumerate(new):
            if seen is None or seen[0].size != old[0].size:
                continue
            y = seen[0] - old[0]  # y = z_new - z_old
            S = old[1] + seen[1] + np.eye(y.size) * moved_std**2  # S = R + R' + Q
            d2[i, j] = float(y @ np.linalg.solve(S, y))  # d² = yᵀ S⁻¹ y
            d2[i, j] /= gate_threshold(probability, y.size)
    # Every pair outside the gate costs the same, so that the solver never trades
    # a pair inside it for two far ones that are merely less far.
    return np.where(d2 <= 1.0, d2, _OUTSIDE)
