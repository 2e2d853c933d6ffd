"""Fusing path estimates of unknown correlation by covariance intersection.

An anchor at hop ``k`` of a re-anchoring (:mod:`anchoring.relations.reanchor`) with
several neighbours at hop ``k − 1`` gets one estimate through each. Those estimates are
*not* independent: paths share the roots' detection errors and their common edges, and
relations created in the same epoch share detection errors. A Kalman/information-form
fusion would count the shared errors twice and report a variance below the truth. They
are therefore fused by **covariance intersection** (Julier & Uhlmann 1997),
``P⁻¹ = Σ ω_i P_i⁻¹`` with convex weights, which is consistent for *any* unknown
cross-correlation whatever the weights. The weights are closed form,
``ω_i ∝ det(P_i)^(−1/d)`` (the fast CI of Niehsen 2002 with the determinant instead of
the trace, which would add metres² to radians²); if the result is less tight (larger
``det``) than the best single path, that path is kept instead.

Each estimate is also gated against the first of its group:
``Cov(e₁ − e₂) = P₁ + P₂ − C − Cᵀ ⪯ 2 (P₁ + P₂)`` for any cross-covariance ``C``, so
``d² = δᵀ (2 (P₁ + P₂))⁻¹ δ`` is returned for the caller's χ² gate.
"""

from __future__ import annotations

import numpy as np

from anchoring.poses import Group

__all__ = ["fuse_paths"]


def _inverse_logdet(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(p⁻¹, log det p)`` for a batch ``(m, d, d)`` of SPD matrices.

    3x3 batches (SE(2)) use the closed-form adjugate: on the small batches of one
    re-anchoring layer it costs a third of LAPACK's per-call overhead.
    """
    if p.shape[-1] != 3:
        return np.linalg.inv(p), np.linalg.slogdet(p)[1]
    a, b, c, d, e, f, g, h, i = p.reshape(-1, 9).T
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g  # cofactors
    det = a * co_a + b * co_b + c * co_c  # det p = a A + b B + c C
    adj = np.stack(
        [
            co_a,
            c * h - b * i,
            b * f - c * e,
            co_b,
            a * i - c * g,
            c * d - a * f,
            co_c,
            b * g - a * h,
            a * e - b * d,
        ],
        axis=-1,
    )  # adj p = cof(p)ᵀ, row by row
    return (adj / det[:, None]).reshape(p.shape), np.log(det)  # p⁻¹ = adj p / det p


def fuse_paths(
    means: np.ndarray, covs: np.ndarray, starts: np.ndarray, group: Group
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fuse groups of path estimates of unknown correlation by covariance intersection.

    Args:
        means: Estimates ``(m, 3)`` or ``(m, 4, 4)``, grouped: the estimates of one
            anchor are contiguous.
        covs: Their covariances ``(m, d, d)``.
        starts: Index of the first estimate of each group, increasing, ``starts[0]``
            is 0.
        group: The pose space operations.

    Returns:
        ``(x, P, d2)``: one fused mean and covariance per group, and for every input
        the gate distance ``d² = δᵀ (2 (P₁ + P_i))⁻¹ δ`` to its group's first estimate.

    >>> from anchoring.poses import GROUPS, Space
    >>> covs = np.stack([np.eye(3), np.eye(3)])
    >>> x, p, d2 = fuse_paths(np.array([[0.0, 0, 0], [0.2, 0, 0]]), covs,
    ...                       np.array([0]), GROUPS[Space.SE2])
    >>> x.round(3).tolist(), np.diag(p[0]).tolist(), d2.round(3).tolist()
    ([[0.1, 0.0, 0.0]], [1.0, 1.0, 1.0], [0.0, 0.01])
    """
    m, dim = len(covs), group.dim
    counts = np.diff(np.append(starts, m))
    grp = np.repeat(np.arange(len(starts)), counts)  # group of every row
    first = starts[grp]
    delta = group.difference(means[first], means)  # x_i = x₁ ⊞ δ_i
    gate_info, _ = _inverse_logdet(
        2.0 * (covs[first] + covs)
    )  # 2(P₁+P_i) ⪰ Cov(e₁−e_i)
    d2 = (delta * (gate_info @ delta[..., None])[..., 0]).sum(-1)  # δᵀ (2(P₁+P_i))⁻¹ δ
    info, logdet = _inverse_logdet(covs)
    raw = np.exp((logdet.min() - logdet) / dim)  # ω_i ∝ det(P_i)^(−1/d), rescaled
    weight = raw / np.add.reduceat(raw, starts)[grp]
    w_info = info * weight[:, None, None]  # ω_i P_i⁻¹
    info_sum = np.add.reduceat(w_info, starts)  # Σ ω_i P_i⁻¹
    vec_sum = np.add.reduceat((w_info @ delta[..., None])[..., 0], starts)
    cov, neg_logdet = _inverse_logdet(info_sum)  # P = (Σ ω_i P_i⁻¹)⁻¹
    cov = 0.5 * (cov + np.swapaxes(cov, -1, -2))
    fused = group.retract(means[starts], (cov @ vec_sum[..., None])[..., 0])
    # x = x₁ ⊞ P Σ ω_i P_i⁻¹ δ_i. Single paths are copied exactly, and a fusion less
    # tight than its best single path gives way to that path.
    single = counts == 1
    fused[single], cov[single] = means[starts[single]], covs[starts[single]]
    best_log = np.minimum.reduceat(logdet, starts)
    worse = ~single & (-neg_logdet > best_log)
    if worse.any():
        is_best = logdet <= best_log[grp]
        best = np.minimum.reduceat(np.where(is_best, np.arange(m), m), starts)
        fused[worse], cov[worse] = means[best[worse]], covs[best[worse]]
    return fused, cov, d2
