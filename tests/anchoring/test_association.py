import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from anchoring import association
from anchoring.association import INFEASIBLE, Pairs, assign, gate


def brute_gate(pred, pcov, meas, mcov, threshold):
    out = []
    for a in range(len(pred)):
        for p in range(len(meas)):
            y = meas[p] - pred[a]
            d2 = y @ np.linalg.inv(pcov[a] + mcov[p]) @ y
            if d2 <= threshold:
                out.append((a, p, d2))
    return out


def random_covs(rng, n, d, scale):
    A = rng.normal(size=(n, d, d)) * scale
    return A @ np.swapaxes(A, -1, -2) + np.eye(d) * scale**2 * 0.1


@pytest.mark.parametrize(("n", "d"), [(5, 2), (12, 3), (300, 3)])
def test_gate_finds_exactly_the_pairs_of_the_brute_force_test(n, d, monkeypatch):
    rng = np.random.default_rng(n)
    pred = rng.uniform(0, 3, (n, d))
    meas = pred[rng.permutation(n)] + rng.normal(0, 0.05, (n, d))
    pcov, mcov = random_covs(rng, n, d, 0.05), random_covs(rng, n, d, 0.03)
    if n == 12:  # also drive the k-d tree path on a small case
        monkeypatch.setattr(association, "TREE_LIMIT", 10)
    pairs = gate(pred, pcov, meas, mcov, 9.0)
    expected = brute_gate(pred, pcov, meas, mcov, 9.0) if n < 300 else None
    if expected is None:  # large case: brute force on a sample of anchors only
        sample = set(range(0, n, 17))
        expected = [
            (a + 0, p, d2)
            for a in sample
            for (_, p, d2) in brute_gate(
                pred[a : a + 1], pcov[a : a + 1], meas, mcov, 9.0
            )
        ]
        got = [
            (r, c) for r, c in zip(pairs.rows, pairs.cols, strict=True) if r in sample
        ]
    else:
        got = list(zip(pairs.rows.tolist(), pairs.cols.tolist(), strict=True))
    assert sorted(got) == sorted((a, p) for a, p, _ in expected)
    assert len(expected) > 0


def test_gate_rejects_mixed_dimensions():
    with pytest.raises(ValueError, match="2D but percepts are 3D"):
        gate(np.zeros((1, 2)), np.eye(2)[None], np.zeros((1, 3)), np.eye(3)[None], 9.0)


def brute_assign(cost, feasible):
    n_r, n_c = cost.shape
    best = (-1, np.inf, None)
    cols = list(range(n_c)) + [None] * n_r
    for perm in itertools.permutations(cols, n_r):
        used = [c for c in perm if c is not None]
        if len(set(used)) != len(used):
            continue
        if any(c is not None and not feasible[r, c] for r, c in enumerate(perm)):
            continue
        size = len(used)
        total = sum(cost[r, c] for r, c in enumerate(perm) if c is not None)
        if size > best[0] or (size == best[0] and total < best[1] - 1e-12):
            best = (size, total, perm)
    return best


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    n_r=st.integers(1, 4),
    n_c=st.integers(1, 4),
    density=st.floats(0.2, 1.0),
)
def test_assignment_is_maximal_and_cheapest_and_uses_each_percept_once(
    seed, n_r, n_c, density
):
    rng = np.random.default_rng(seed)
    feasible = rng.random((n_r, n_c)) < density
    cost = rng.random((n_r, n_c))
    rows, cols = np.nonzero(feasible)
    pairs = Pairs(rows, cols, np.zeros(rows.size))
    result = assign(pairs, cost[rows, cols], n_r, n_c)
    used = result[result >= 0]
    assert len(set(used.tolist())) == used.size  # no percept feeds two anchors
    assert all(feasible[r, c] for r, c in enumerate(result) if c >= 0)
    size, total, _ = brute_assign(cost, feasible)
    assert used.size == size
    got = sum(cost[r, c] for r, c in enumerate(result) if c >= 0)
    assert got == pytest.approx(total)


def test_assignment_splits_large_problems_into_components(monkeypatch):
    monkeypatch.setattr(association, "DENSE_LIMIT", 1)
    rng = np.random.default_rng(3)
    n = 40
    blocks = [np.arange(i, i + 4) for i in range(0, n, 4)]
    rows, cols, cost = [], [], []
    for block in blocks:
        for r in block:
            for c in block:
                rows.append(r), cols.append(c), cost.append(rng.random())
    pairs = Pairs(np.array(rows), np.array(cols), np.zeros(len(rows)))
    result = assign(pairs, np.array(cost), n, n)
    dense = np.full((n, n), INFEASIBLE)
    dense[rows, cols] = cost
    r, c = linear_sum_assignment(dense)
    assert dense[np.arange(n), result].sum() == pytest.approx(dense[r, c].sum())


def test_assignment_rejects_infeasible_costs():
    pairs = Pairs(np.array([0]), np.array([0]), np.zeros(1))
    with pytest.raises(ValueError, match="finite"):
        assign(pairs, np.array([np.nan]), 1, 1)
