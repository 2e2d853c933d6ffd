"""Absolute poses along breadth-first tree paths, for re-anchoring many objects at once.

Every derived anchor ``c`` has a tree path ``root → … → parent(c) → c`` of relations
``ρ₁ … ρ_k``; its pose is ``x_root ⊕ ρ₁ ⊕ … ⊕ ρ_k`` with first-order covariance. Both
functions here compute that for all anchors with *pointer jumping* (Wyllie's list
ranking): each round every anchor combines its accumulated value with its current
ancestor's and jumps to the ancestor's ancestor, so depth ``k`` costs ``⌈log₂ k⌉``
vectorised rounds instead of ``k``.

* :func:`tree_estimates` is generic: a round composes Gaussian poses (associative, and
  first-order propagation follows the chain rule, so the result equals composing hop
  by hop).
* :func:`se2_tree_estimates` is the SE(2) fast path. There the path pose and its
  covariance are *sums* over the path's relations, so a round is one addition:
  ``θ_c = θ_r + Σ ρθ_e``; ``p_c = p_r + Σ R(φ_e) ρxy_e`` (``φ_e`` the absolute heading
  of the relation's reference); and, with ``u = (−y, x)`` and ``l_e = u_c − u_e`` the
  lever arm from the relation's target ``e`` to ``c``, the Jacobian of ``x_c`` w.r.t.
  ``ρ_e`` is ``M_e = [[R(φ_e), l_e], [0, 1]]``, so
  ``Σ_c = M_r Σ_r M_rᵀ + Σ_e M_e Σ_ρe M_eᵀ`` expands into fifteen path sums
  (``S = R Σxy Rᵀ``, ``s = R σxyθ``, ``w = σθθ`` and their products with ``u``)
  combined with ``u_c`` at the end.
"""

from __future__ import annotations

import numpy as np

from anchoring.poses import Group, wrap_angle


def _jumps(
    parent_pos: np.ndarray,
) -> tuple[list[tuple[np.ndarray, np.ndarray]], np.ndarray]:
    """Return the pointer-jumping rounds ``(active, up)`` and each node's root slot.

    Args:
        parent_pos: Position of each node's tree parent among the nodes, ``-1`` when
            the parent is a root.

    Returns:
        The rounds to replay (``acc[active] ∘= acc[up]``), and for each node the
        position of the last ancestor reached (``-1`` entries end at a root).
    """
    anc = parent_pos.copy()
    rounds: list[tuple[np.ndarray, np.ndarray]] = []
    while True:
        active = np.flatnonzero(anc >= 0)
        if not active.size:
            return rounds, anc
        up = anc[active]
        rounds.append((active, up))
        anc[active] = anc[up]  # jump: ancestor ← ancestor's ancestor


def _prefix_sums(
    values: np.ndarray, rounds: list[tuple[np.ndarray, np.ndarray]]
) -> np.ndarray:
    """Sum ``values`` over every node's tree path by replaying the jumping rounds."""
    acc = values.copy()
    for active, up in rounds:
        acc[active] = acc[active] + acc[up]  # both sides read before the round
    return acc


def tree_estimates(
    group: Group,
    rel_means: np.ndarray,
    rel_covs: np.ndarray,
    parent_pos: np.ndarray,
    root_means: np.ndarray,
    root_covs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Compose every node's tree path by pointer jumping (any pose space).

    Args:
        group: The pose space operations.
        rel_means: ``γρ(parent, node)`` for every node, ``(m, ...)``.
        rel_covs: Their covariances ``(m, d, d)``.
        parent_pos: Position of each node's parent among the nodes, ``-1`` for a root.
        root_means: The pose of each node's root, ``(m, ...)``.
        root_covs: Their covariances.

    Returns:
        Means and covariances ``x_root ⊕ γ(root, node)`` of every node.
    """
    acc_mean, acc_cov = rel_means.copy(), rel_covs.copy()
    anc = parent_pos.copy()
    while True:
        active = np.flatnonzero(anc >= 0)
        if not active.size:
            break
        up = anc[active]
        mean, cov = group.compose_gaussian(
            acc_mean[up], acc_cov[up], acc_mean[active], acc_cov[active]
        )  # γ(anc(anc), node) = γ(anc(anc), anc) ⊕ γ(anc, node): disjoint path parts
        acc_mean[active], acc_cov[active], anc[active] = mean, cov, anc[up]
    # x = x_root ⊕ γ(root, node), Σ = J Σ_root Jᵀ + J Σ_γ Jᵀ
    return group.compose_gaussian(root_means, root_covs, acc_mean, acc_cov)


def se2_tree_estimates(
    rel_means: np.ndarray,
    rel_covs: np.ndarray,
    parent_pos: np.ndarray,
    root_means: np.ndarray,
    root_covs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Compose every node's SE(2) tree path as path sums (same result, fewer steps).

    Args:
        rel_means: ``γρ(parent, node)`` for every node, ``(m, 3)``.
        rel_covs: Their covariances ``(m, 3, 3)``.
        parent_pos: Position of each node's parent among the nodes, ``-1`` for a root.
        root_means: The pose of each node's root, ``(m, 3)``.
        root_covs: Their covariances ``(m, 3, 3)``.

    Returns:
        Means and covariances of every node.
    """
    rounds, _ = _jumps(parent_pos)
    xr, pr = root_means, root_covs
    theta = xr[:, 2] + _prefix_sums(rel_means[:, 2], rounds)  # θ_c = θ_r + Σ ρθ_e
    phi = theta - rel_means[:, 2]  # heading of each relation's reference
    cos, sin = np.cos(phi), np.sin(phi)
    rx, ry = rel_means[:, 0], rel_means[:, 1]
    step = np.stack([cos * rx - sin * ry, sin * rx + cos * ry], -1)  # R(φ_e) ρxy_e
    xy = xr[:, :2] + _prefix_sums(step, rounds)  # p_c = p_r + Σ R(φ_e) ρxy_e
    u0, u1 = -xy[:, 1], xy[:, 0]  # u = (−y, x): J's lever-arm column is u_c − u_e
    q = rel_covs.reshape(-1, 9)
    qxx, qxy, qxt, qyy, qyt, w = q[:, 0], q[:, 1], q[:, 2], q[:, 4], q[:, 5], q[:, 8]
    cc, ss, cs = cos * cos, sin * sin, cos * sin
    s0 = cos * qxt - sin * qyt  # s = R σxyθ
    s1 = sin * qxt + cos * qyt
    terms = np.stack(
        [
            cc * qxx - 2 * cs * qxy + ss * qyy,  # S = R Σxy Rᵀ (xx, xy, yy)
            cs * (qxx - qyy) + (cc - ss) * qxy,
            ss * qxx + 2 * cs * qxy + cc * qyy,
            s0,
            s1,
            w,
            w * u0,  # Σ w u
            w * u1,
            w * u0 * u0,  # Σ w u uᵀ
            w * u0 * u1,
            w * u1 * u1,
            s0 * u0,  # Σ s uᵀ
            s0 * u1,
            s1 * u0,
            s1 * u1,
        ],
        -1,
    )
    t = _prefix_sums(terms, rounds).T
    s_xx, s_xy, s_yy, sum0, sum1, big_w = t[0], t[1], t[2], t[3], t[4], t[5]
    wu0, wu1, wuu00, wuu01, wuu11 = t[6], t[7], t[8], t[9], t[10]
    su00, su01, su10, su11 = t[11], t[12], t[13], t[14]
    # Σ_e M_e Σ_ρe M_eᵀ with l_e = u_c − u_e:
    # xy: ΣS + Σs u_cᵀ + u_c Σsᵀ − Σ s uᵀ − (Σ s uᵀ)ᵀ + W u_c u_cᵀ − u_c Σwuᵀ − Σwu u_cᵀ
    #     + Σ w u uᵀ;  xθ: Σs + W u_c − Σ w u;  θθ: W
    o_xx = s_xx + 2 * sum0 * u0 - 2 * su00 + big_w * u0 * u0 - 2 * u0 * wu0 + wuu00
    o_yy = s_yy + 2 * sum1 * u1 - 2 * su11 + big_w * u1 * u1 - 2 * u1 * wu1 + wuu11
    o_xy = (
        s_xy
        + sum0 * u1
        + u0 * sum1
        - su01
        - su10
        + big_w * u0 * u1
        - u0 * wu1
        - wu0 * u1
        + wuu01
    )
    o_xt = sum0 + big_w * u0 - wu0
    o_yt = sum1 + big_w * u1 - wu1
    # The root: M_r = [[I, l_r], [0, 1]] with l_r = u_c − u_r.
    l0, l1 = u0 + xr[:, 1], u1 - xr[:, 0]
    p = pr.reshape(-1, 9)
    pxx, pxy, pxt, pyy, pyt, ptt = p[:, 0], p[:, 1], p[:, 2], p[:, 4], p[:, 5], p[:, 8]
    o_xx = o_xx + pxx + 2 * l0 * pxt + l0 * l0 * ptt
    o_yy = o_yy + pyy + 2 * l1 * pyt + l1 * l1 * ptt
    o_xy = o_xy + pxy + l0 * pyt + l1 * pxt + l0 * l1 * ptt
    o_xt = o_xt + pxt + l0 * ptt
    o_yt = o_yt + pyt + l1 * ptt
    o_tt = big_w + ptt
    mean = np.column_stack([xy, wrap_angle(theta)])
    flat = [o_xx, o_xy, o_xt, o_xy, o_yy, o_yt, o_xt, o_yt, o_tt]
    return mean, np.stack(flat, -1).reshape(-1, 3, 3)
