"""Data association: which percept feeds which anchor, decided globally.

Two steps. :func:`gate` finds the (anchor, percept) pairs whose squared Mahalanobis
distance d² = yᵀ (P_a + R_p)⁻¹ y is below a χ² threshold, without forming all A x P
innovation covariances: since P_a + R_p ⪯ P_a + r_max I, d² ≥ ‖y‖² / λ_max, so a
Euclidean radius per anchor (λ_max bounded by the trace) discards the far pairs first
(by a k-d tree for large A x P), and only the survivors get the exact test.
:func:`assign` then solves the assignment over the surviving pairs with
``scipy.optimize.linear_sum_assignment``: an anchor and a percept that are each
other's only candidate are paired directly, the rest is solved per connected
component; no percept feeds two anchors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from anchoring.kalman import inverse_spd

#: Cost of a pair that is not allowed (kept finite so the solver always has a solution).
INFEASIBLE = 1e6


@dataclass(frozen=True, slots=True)
class Pairs:
    """Candidate (anchor, percept) pairs in coordinate form.

    Attributes:
        rows: (k,) anchor indices.
        cols: (k,) percept indices.
        d2: (k,) squared Mahalanobis distances (0 for pairs not gated in space).
        S_inv: (k, d, d) inverse innovation covariances of spatially gated pairs,
            kept for the Kalman update of the chosen ones; None otherwise.
    """

    rows: np.ndarray
    cols: np.ndarray
    d2: np.ndarray
    S_inv: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.rows.size)

    def subset(self, keep: np.ndarray) -> Pairs:
        """Return the pairs where ``keep`` is True."""
        S_inv = None if self.S_inv is None else self.S_inv[keep]
        return Pairs(self.rows[keep], self.cols[keep], self.d2[keep], S_inv)


def gate(
    predicted: np.ndarray,
    predicted_cov: np.ndarray,
    measured: np.ndarray,
    measured_cov: np.ndarray,
    threshold: float,
) -> Pairs:
    """Return every pair with yᵀ (P_a + R_p)⁻¹ y <= ``threshold``.

    Args:
        predicted: (A, d) predicted positions.
        predicted_cov: (A, d, d) their covariances (positive semi-definite).
        measured: (P, d) measured positions.
        measured_cov: (P, d, d) measurement covariances (positive definite).
        threshold: Gate on d², e.g. :func:`anchoring.kalman.gate_threshold`.

    Returns:
        The pairs inside the gate, sorted by anchor then percept.

    Raises:
        ValueError: If the dimensions of anchors and percepts differ.

    >>> pairs = gate(np.zeros((1, 2)), np.eye(2)[None], np.array([[1.0, 0], [9, 9]]),
    ...              np.stack([np.eye(2)] * 2), 9.21)
    >>> pairs.cols.tolist(), pairs.d2.tolist()
    ([0], [0.5])
    """
    n_a, n_p = predicted.shape[0], measured.shape[0]
    empty = Pairs(np.zeros(0, int), np.zeros(0, int), np.zeros(0))
    if n_a == 0 or n_p == 0:
        return empty
    if predicted.shape[1] != measured.shape[1]:
        raise ValueError(
            f"anchors are {predicted.shape[1]}D but percepts are {measured.shape[1]}D"
        )
    # S = P_a + R_p ⪯ P_a + r_max I, so d² >= ‖y‖² / λ_max(P_a + r_max I): a radius.
    # λ_max <= trace for a PSD matrix: a looser but much cheaper bound than eigvalsh.
    r_max = float(np.trace(measured_cov, axis1=1, axis2=2).max())
    lam = np.trace(predicted_cov, axis1=1, axis2=2) + r_max
    radius2 = threshold * lam * (1 + 1e-9) + 1e-12  # ‖y‖² beyond this cannot pass
    rows, cols = _within(predicted, measured, radius2)
    if rows.size == 0:
        return empty
    y = measured[cols] - predicted[rows]  # y = z - H x⁻
    S_inv = inverse_spd(predicted_cov[rows] + measured_cov[cols])  # S = H P Hᵀ + R
    d2 = np.einsum("ki,kij,kj->k", y, S_inv, y)  # d² = yᵀ S⁻¹ y
    keep = d2 <= threshold
    if keep.all():  # the radius is tight: often nothing more to drop
        return Pairs(rows, cols, d2, S_inv)
    return Pairs(rows[keep], cols[keep], d2[keep], S_inv[keep])


#: Above this many anchor-percept pairs, near pairs are found with a k-d tree.
TREE_LIMIT = 65536


def _within(
    predicted: np.ndarray, measured: np.ndarray, radius2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return the (anchor, percept) index pairs with ‖z_p - ẑ_a‖² <= radius2[a]."""
    if predicted.shape[0] * measured.shape[0] <= TREE_LIMIT:
        # ‖z - ẑ‖² = ‖ẑ‖² + ‖z‖² - 2 ẑ·z, without an (A, P, d) array, summed in
        # place. Only a pre-filter: its rounding is far inside the radius' margin.
        dist2 = (predicted * -2.0) @ measured.T
        dist2 += np.einsum("ai,ai->a", predicted, predicted)[:, None]
        dist2 += np.einsum("pi,pi->p", measured, measured)
        near = np.flatnonzero(dist2 <= radius2[:, None])  # row-major, like nonzero
        return np.divmod(near, measured.shape[0])  # a 2-D nonzero costs 4x more
    near = cKDTree(predicted).sparse_distance_matrix(
        cKDTree(measured), float(np.sqrt(radius2.max())), output_type="ndarray"
    )
    rows, cols = near["i"].astype(int), near["j"].astype(int)
    keep = near["v"] ** 2 <= radius2[rows]
    order = np.lexsort((cols[keep], rows[keep]))
    return rows[keep][order], cols[keep][order]


def assign(pairs: Pairs, cost: np.ndarray, n_rows: int, n_cols: int) -> np.ndarray:
    """Assign percepts to anchors over the candidate pairs at least total cost.

    Among assignments of the largest possible size (every anchor that can get a
    percept gets one), the one of least total cost is chosen. An anchor and a percept
    that are each other's only candidate are paired directly; the rest is solved by
    ``linear_sum_assignment``, per connected component when it is large.

    Args:
        pairs: Candidate pairs (no pair may repeat).
        cost: (k,) cost of each pair, finite and below :data:`INFEASIBLE`.
        n_rows: Number of anchors.
        n_cols: Number of percepts.

    Returns:
        (n_rows,) percept index per anchor, -1 where none is assigned.

    >>> pairs = Pairs(np.array([0, 0, 1]), np.array([0, 1, 0]), np.zeros(3))
    >>> assign(pairs, np.array([0.1, 0.2, 0.1]), 2, 2).tolist()
    [1, 0]
    """
    return pair_columns(pairs, assign_pairs(pairs, cost, n_rows, n_cols))


def pair_columns(pairs: Pairs, chosen: np.ndarray) -> np.ndarray:
    """Map chosen pair indices (-1 for none) to percept indices (-1 for none)."""
    result = np.full(chosen.shape, -1, dtype=int)
    hit = chosen >= 0
    result[hit] = pairs.cols[chosen[hit]]
    return result


def assign_pairs(
    pairs: Pairs, cost: np.ndarray, n_rows: int, n_cols: int
) -> np.ndarray:
    """Return, per anchor, the index of its assigned pair in ``pairs`` (-1 if none).

    See :func:`assign`, which maps these to percept indices.

    Raises:
        ValueError: If a cost is not finite or not below :data:`INFEASIBLE`.
    """
    result = np.full(n_rows, -1, dtype=int)
    if len(pairs) == 0:
        return result
    cost = np.asarray(cost, dtype=float)
    if not (np.isfinite(cost).all() and (cost < INFEASIBLE).all()):
        raise ValueError("pair costs must be finite and below INFEASIBLE")
    row_degree = np.bincount(pairs.rows, minlength=n_rows)
    col_degree = np.bincount(pairs.cols, minlength=n_cols)
    single = (row_degree[pairs.rows] == 1) & (col_degree[pairs.cols] == 1)
    result[pairs.rows[single]] = np.flatnonzero(single)
    rest = np.flatnonzero(~single)
    if rest.size == 0:
        return result
    rows, cols, c = pairs.rows[rest], pairs.cols[rest], cost[rest]
    if np.unique(rows).size <= DENSE_LIMIT:
        _solve(rows, cols, c, rest, result)
        return result
    graph = coo_matrix(
        (np.ones(rows.size), (rows, n_rows + cols)),
        shape=(n_rows + n_cols, n_rows + n_cols),
    )
    _, labels = connected_components(graph, directed=False)
    label = labels[rows]
    order = np.argsort(label, kind="stable")
    bounds = np.flatnonzero(np.diff(label[order])) + 1
    for part in np.split(order, bounds):
        _solve(rows[part], cols[part], c[part], rest[part], result)
    return result


def drop_ambiguous(
    pairs: Pairs, score: np.ndarray, chosen: np.ndarray, n_cols: int, ratio: float
) -> np.ndarray:
    """Unassign every anchor whose chosen pair has a close rival.

    A rival is another candidate pair of the same anchor whose percept no anchor
    was assigned; it is close when its score is at least ``ratio`` times the
    chosen pair's. Such a frame cannot say which of the two percepts is the
    anchor's object (one may be a false positive), so the anchor gets none.

    Args:
        pairs: Candidate pairs.
        score: (k,) score of each pair in [0, 1] (higher is better).
        chosen: Per anchor, the index of its chosen pair or -1
            (:func:`assign_pairs`).
        n_cols: Number of percepts.
        ratio: Closeness, in (0, 1].

    Returns:
        ``chosen`` with -1 for the ambiguous anchors (a new array).

    >>> pairs = Pairs(np.array([0, 0, 1]), np.array([0, 1, 2]), np.zeros(3))
    >>> drop_ambiguous(pairs, np.array([0.9, 0.8, 0.9]), np.array([0, 2]), 3, 0.5)
    array([-1,  2])
    >>> drop_ambiguous(pairs, np.array([0.9, 0.3, 0.9]), np.array([0, 2]), 3, 0.5)
    array([0, 2])
    """
    out = np.array(chosen, dtype=int, copy=True)
    hit = out >= 0
    if not hit.any():
        return out
    taken = np.zeros(n_cols, dtype=bool)
    taken[pairs.cols[out[hit]]] = True
    best = np.zeros(out.size)
    best[hit] = score[out[hit]]
    rival = np.zeros(out.size)
    free = ~taken[pairs.cols]
    np.maximum.at(rival, pairs.rows[free], score[free])  # best free rival per anchor
    out[hit & (rival >= ratio * best) & (rival > 0.0)] = -1
    return out


#: Largest number of anchors solved as one dense block without splitting components.
DENSE_LIMIT = 64


def _solve(
    rows: np.ndarray,
    cols: np.ndarray,
    cost: np.ndarray,
    ids: np.ndarray,
    out: np.ndarray,
) -> None:
    """Solve one block densely; write the chosen pair ids (``ids``) into ``out``."""
    row_ids, r = np.unique(rows, return_inverse=True)
    col_ids, k = np.unique(cols, return_inverse=True)
    dense = np.full((row_ids.size, col_ids.size), INFEASIBLE)
    dense[r, k] = cost
    which = np.full((row_ids.size, col_ids.size), -1)
    which[r, k] = ids
    chosen_r, chosen_k = linear_sum_assignment(dense)
    ok = dense[chosen_r, chosen_k] < INFEASIBLE
    out[row_ids[chosen_r[ok]]] = which[chosen_r[ok], chosen_k[ok]]
