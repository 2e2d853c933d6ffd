"""One anchoring cycle on arrays: predict, match, gate, assign, update.

This is the vectorised core that :mod:`anchoring.track` wraps for anchors and that the
benchmark times. Anchors enter as stacked Kalman states ``x`` (A, n) and ``P``
(A, n, n) with a ``has_state`` mask (an anchor whose object was never localised is
matched on its description only); percepts enter as a :class:`PerceptTable`.

Score of a pair (anchor a, percept p) = T(Π_a(p), exp(-d²/2), extra), where Π_a(p) is
the possibility of a's description on p, d² the Mahalanobis distance to a's predicted
position, and ``extra`` an optional caller score (the remembered-signature similarity
of Reacquire). Pairs outside the gate, under ``min_degree`` or vetoed are not
candidates; the cost of a candidate is 1 - score.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from anchoring.association import (
    Pairs,
    assign_pairs,
    drop_ambiguous,
    gate,
    pair_columns,
)
from anchoring.description import SymbolicDescription
from anchoring.kalman import (
    constant_velocity,
    correct_position,
    gate_threshold,
    inverse_spd,
)
from anchoring.kalman import predict as kf_predict
from anchoring.matching import (
    TNORMS,
    CompiledDescriptions,
    DescriptionIndex,
    cached_index,
    evaluate,
    pair_possibility,
    tnorm,
)
from anchoring.predicates import Grounding
from anchoring.table import PerceptTable

#: Optional per-pair hook: (rows, cols) -> (k,) array (scores in [0, 1] or veto mask).
PairHook = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True, slots=True)
class CycleParams:
    """Configuration of the matching and filtering of one cycle.

    Attributes:
        accel_std: Acceleration noise std (m/s²) of the constant-velocity model.
        gate_probability: Probability that the gate keeps the true percept.
        min_degree: Least description possibility for a percept to be a candidate.
        tnorm: Name of the t-norm.
        ambiguity: A frame is ambiguous for an anchor when a rival candidate (a
            percept no other anchor took) scores at least this fraction of its
            chosen one: the anchor is then updated by prediction only, not by a
            choice between look-alikes (:func:`anchoring.association.drop_ambiguous`).
            0 (the default) always chooses.
    """

    accel_std: float = 1.0
    gate_probability: float = 0.99
    min_degree: float = 0.5
    tnorm: str = "min"
    ambiguity: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.accel_std) and self.accel_std >= 0):
            raise ValueError(f"accel_std must be finite and >= 0, got {self.accel_std}")
        if not 0.0 < self.gate_probability < 1.0:
            raise ValueError(
                f"gate_probability must be in (0, 1): {self.gate_probability}"
            )
        if not 0.0 < self.min_degree <= 1.0:
            raise ValueError(f"min_degree must be in (0, 1], got {self.min_degree}")
        if not 0.0 <= self.ambiguity <= 1.0:
            raise ValueError(f"ambiguity must be in [0, 1], got {self.ambiguity}")
        if self.tnorm not in TNORMS:
            raise ValueError(
                f"unknown t-norm {self.tnorm!r}; choose from {sorted(TNORMS)}"
            )


@dataclass(frozen=True, slots=True, eq=False)
class CycleResult:
    """What one cycle decided.

    The arrays are results, not buffers: ``x`` and ``P`` are the very arrays of the
    prediction when no anchor was updated, so nothing may write into them.

    Attributes:
        x: (A, n) states after update (prediction only where nothing was assigned).
        P: (A, n, n) covariances after update.
        predicted_x: (A, n) states after prediction, before any update.
        predicted_P: (A, n, n) covariances after prediction.
        assigned: (A,) percept row per anchor, -1 if none.
        score: (A,) score of the assigned pair (0 where none).
        d2: (A,) squared Mahalanobis distance of the assigned pair (nan where none).
        vetoed: Candidate pairs removed by the veto hook.
        index: The resolved descriptions.
        compiled: The membership degrees of every predicate on every percept.
    """

    x: np.ndarray
    P: np.ndarray
    predicted_x: np.ndarray
    predicted_P: np.ndarray
    assigned: np.ndarray
    score: np.ndarray
    d2: np.ndarray
    vetoed: Pairs
    index: DescriptionIndex
    compiled: CompiledDescriptions


def _no_pairs() -> Pairs:
    empty = Pairs(np.zeros(0, int), np.zeros(0, int), np.zeros(0))
    for array in (empty.rows, empty.cols, empty.d2):
        array.setflags(write=False)  # shared by every cycle without a veto
    return empty


_NO_PAIRS = _no_pairs()


def predict_states(
    x: np.ndarray, P: np.ndarray, dt: float, accel_std: float
) -> tuple[np.ndarray, np.ndarray]:
    """Predict stacked constant-velocity states ``dt`` seconds ahead.

    Raises:
        ValueError: If ``dt`` is negative or not finite, or the states are not 2D/3D.
    """
    dim = x.shape[-1] // 2
    F, Q = constant_velocity(dim, dt, accel_std)  # validates dt >= 0
    return kf_predict(x, P, F, Q)


def candidate_pairs(
    xp: np.ndarray,
    Pp: np.ndarray,
    has_state: np.ndarray,
    table: PerceptTable,
    threshold: float,
) -> Pairs:
    """Return spatially gated pairs, plus every pair of an anchor without a state."""
    n_p = len(table)
    dim = xp.shape[-1] // 2
    if has_state.all() and table.has_position.all() and n_p:  # the common case
        if table.dim != dim:
            raise ValueError(f"anchors are {dim}D but percepts are {table.dim}D")
        return gate(
            xp[:, :dim],
            Pp[:, :dim, :dim],
            table.positions,
            table.position_cov,
            threshold,
        )
    stated = np.flatnonzero(has_state)
    located = np.flatnonzero(table.has_position)
    parts = []
    if stated.size and located.size:
        if table.dim != dim:
            raise ValueError(f"anchors are {dim}D but percepts are {table.dim}D")
        spatial = gate(
            xp[stated, :dim],
            Pp[stated, :dim, :dim],
            table.positions[located],
            table.position_cov[located],
            threshold,
        )
        parts.append(Pairs(stated[spatial.rows], located[spatial.cols], spatial.d2))
    blind = np.flatnonzero(~has_state)
    if blind.size and n_p:
        rows = np.repeat(blind, n_p)
        parts.append(
            Pairs(rows, np.tile(np.arange(n_p), blind.size), np.zeros(rows.size))
        )
    if not parts:
        return Pairs(np.zeros(0, int), np.zeros(0, int), np.zeros(0))
    if len(parts) == 1:
        return parts[0]
    return Pairs(
        *(
            np.concatenate([getattr(p, f) for p in parts])
            for f in ("rows", "cols", "d2")
        )
    )


def run_cycle(
    x: np.ndarray,
    P: np.ndarray,
    has_state: np.ndarray,
    descriptions: Sequence[SymbolicDescription] | DescriptionIndex,
    table: PerceptTable,
    dt: float,
    grounding: Grounding,
    params: CycleParams,
    *,
    extra_score: PairHook | None = None,
    veto: PairHook | None = None,
    prediction: tuple[np.ndarray, np.ndarray] | None = None,
) -> CycleResult:
    """Run one anchoring cycle for A anchors against the percepts of ``table``.

    Args:
        x: (A, n) states (rows without a state are ignored placeholders).
        P: (A, n, n) covariances.
        has_state: (A,) bool.
        descriptions: The A symbolic descriptions, or their index (built once with
            :func:`anchoring.matching.index_descriptions` and reused across cycles).
        table: The percepts of this cycle.
        dt: Time since the states' time, >= 0.
        grounding: The predicate grounding relation g.
        params: Matching and filtering configuration.
        extra_score: Optional further score of each candidate pair, in [0, 1].
        veto: Optional hook returning True for candidate pairs that must not match.
        prediction: Already predicted ``(x, P)`` replacing the constant-velocity
            prediction (used by Reacquire's longer-horizon models).

    Returns:
        The updated states, the assignment and the vetoed pairs.

    Raises:
        ValueError: On negative ``dt``, mismatched shapes or dimensions.
        UnknownPredicateError: If a description uses an ungrounded predicate.
    """
    n_a = len(descriptions)
    if x.shape[0] != n_a or P.shape[0] != n_a or has_state.shape != (n_a,):
        raise ValueError(f"need {n_a} states, covariances and has_state flags")
    xp, Pp = (
        prediction
        if prediction is not None
        else predict_states(x, P, dt, params.accel_std)
    )
    dim = x.shape[-1] // 2
    if not isinstance(descriptions, DescriptionIndex):
        descriptions = cached_index(descriptions, grounding)
    compiled = evaluate(descriptions, table)
    threshold = gate_threshold(params.gate_probability, dim)
    pairs = candidate_pairs(xp, Pp, has_state, table, threshold)
    possibility = pair_possibility(compiled, pairs.rows, pairs.cols, params.tnorm)
    keep = possibility >= params.min_degree
    if not keep.all():
        pairs, possibility = pairs.subset(keep), possibility[keep]
    vetoed = _NO_PAIRS
    if veto is not None and len(pairs):
        mask = np.asarray(veto(pairs.rows, pairs.cols), dtype=bool)
        vetoed, pairs, possibility = (
            pairs.subset(mask),
            pairs.subset(~mask),
            possibility[~mask],
        )
    op = tnorm(params.tnorm)
    score = op(possibility, np.exp(-0.5 * pairs.d2))  # spatial degree e^{-d²/2}
    if extra_score is not None and len(pairs):
        extra = np.asarray(extra_score(pairs.rows, pairs.cols), float)
        score = op(score, np.minimum(np.maximum(extra, 0.0), 1.0))
    chosen = assign_pairs(pairs, 1.0 - score, n_a, len(table))
    if params.ambiguity > 0.0:
        chosen = drop_ambiguous(pairs, score, chosen, len(table), params.ambiguity)
    assigned = pair_columns(pairs, chosen)
    x_new, P_new, best_score, best_d2 = _correct_assigned(
        xp, Pp, has_state, table, pairs, score, chosen, assigned
    )
    return CycleResult(
        x_new,
        P_new,
        xp,
        Pp,
        assigned,
        best_score,
        best_d2,
        vetoed,
        descriptions,
        compiled,
    )


def _correct_assigned(
    xp: np.ndarray,
    Pp: np.ndarray,
    has_state: np.ndarray,
    table: PerceptTable,
    pairs: Pairs,
    score: np.ndarray,
    chosen: np.ndarray,
    assigned: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Correct every anchor assigned a percept with a position (Kalman update).

    Args:
        xp: (A, n) predicted states.
        Pp: (A, n, n) predicted covariances.
        has_state: (A,) bool.
        table: The percepts of this cycle.
        pairs: The candidate pairs after gating and vetoes.
        score: Each pair's score.
        chosen: Per anchor, the index of its chosen pair, or -1.
        assigned: Per anchor, the percept column assigned, or -1.

    Returns:
        ``(x, P, best_score, best_d2)``: the states after update (the predicted
        arrays themselves when nothing is corrected), and each anchor's chosen
        pair's score and squared Mahalanobis distance (0 and NaN without one).
    """
    n_a, dim = len(xp), xp.shape[-1] // 2
    x_new, P_new = xp, Pp
    best_score, best_d2 = np.zeros(n_a), np.full(n_a, np.nan)
    hit = np.flatnonzero(chosen >= 0)
    if hit.size:
        index = chosen[hit]
        best_score[hit], best_d2[hit] = score[index], pairs.d2[index]
        spatial = hit[has_state[hit] & table.has_position[assigned[hit]]]
        if spatial.size:
            cols = assigned[spatial]
            R = table.position_cov[cols]
            if pairs.S_inv is not None and spatial.size == hit.size:
                S_inv = pairs.S_inv[index]  # computed by the gate for these pairs
            else:
                S_inv = inverse_spd(Pp[spatial, :dim, :dim] + R)  # S = H P Hᵀ + R
            z = table.positions[cols]
            if spatial.size == n_a:  # every anchor updated: no gather, no patch
                x_new, P_new = correct_position(xp, Pp, z, R, S_inv)
            else:
                x_up, P_up = correct_position(xp[spatial], Pp[spatial], z, R, S_inv)
                x_new, P_new = xp.copy(), Pp.copy()
                x_new[spatial], P_new[spatial] = x_up, P_up
    return x_new, P_new, best_score, best_d2
