"""Tree-path composition: the SE(2) path-sum fast path equals pointer jumping."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.poses import GROUPS, Space, se2_compose
from anchoring.relations.tree import se2_tree_estimates, tree_estimates


def random_forest(rng: np.random.Generator, m: int, n_roots: int):
    """Nodes 0..m-1 in BFS order; each one's parent is an earlier node or a root."""
    parent_pos = np.array([rng.integers(-1, i) if i else -1 for i in range(m)])
    root_of = np.empty(m, dtype=int)
    for i in range(m):
        root_of[i] = (
            rng.integers(n_roots) if parent_pos[i] < 0 else root_of[parent_pos[i]]
        )
    root_means = rng.normal(size=(n_roots, 3)) * [2.0, 2.0, 1.0]
    roots = rng.normal(size=(n_roots, 3, 3)) * 0.03
    root_covs = roots @ np.swapaxes(roots, -1, -2) + 1e-5 * np.eye(3)
    rel = rng.normal(size=(m, 3)) * [1.0, 1.0, 0.7]
    r = rng.normal(size=(m, 3, 3)) * 0.03
    rel_covs = r @ np.swapaxes(r, -1, -2) + 1e-5 * np.eye(3)
    return rel, rel_covs, parent_pos, root_means[root_of], root_covs[root_of]


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 60), st.integers(1, 3))
def test_se2_path_sums_equal_pointer_jumping(seed: int, m: int, n_roots: int) -> None:
    args = random_forest(np.random.default_rng(seed), m, n_roots)
    fast_mean, fast_cov = se2_tree_estimates(*args)
    mean, cov = tree_estimates(GROUPS[Space.SE2], *args)
    np.testing.assert_allclose(
        GROUPS[Space.SE2].difference(mean, fast_mean), 0.0, atol=1e-9
    )
    np.testing.assert_allclose(fast_cov, cov, rtol=1e-7, atol=1e-10)
    assert np.allclose(fast_cov, np.swapaxes(fast_cov, -1, -2))


def test_pointer_jumping_equals_hop_by_hop_on_a_chain() -> None:
    rng = np.random.default_rng(4)
    rel, rel_covs, _, root_means, root_covs = random_forest(rng, 9, 1)
    parent_pos = np.arange(-1, 8)  # a chain: node i hangs from node i - 1
    mean, cov = tree_estimates(
        GROUPS[Space.SE2], rel, rel_covs, parent_pos, root_means, root_covs
    )
    x, p = root_means[0], root_covs[0]
    for i in range(9):
        x, ja, jb = se2_compose(x, rel[i])
        p = ja @ p @ ja.T + jb @ rel_covs[i] @ jb.T
        np.testing.assert_allclose(mean[i], x, atol=1e-9)
        np.testing.assert_allclose(cov[i], p, rtol=1e-8, atol=1e-12)
