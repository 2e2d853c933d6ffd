"""Re-anchoring through a net of relations: multi-hop composition and path fusion.

Pure functions over the networkx graph that :class:`anchoring.relations.RelationNet`
wraps (edge attribute :data:`RELATION` holds a :class:`Relation`, stored once in one
direction and inverted when read the other way).

How several paths are fused, and why. A breadth-first search from the anchors grounded
in this pose epoch (the roots) gives every other reachable anchor a hop count. Each
anchor at hop ``k`` receives one estimate over every relation from an anchor at hop
``k − 1`` (``parent ⊕ ρ``, first-order covariance ``J_p Σ_p J_pᵀ + J_ρ Σ_ρ J_ρᵀ``);
recursively that covers every shortest path. Those estimates are *not* independent:
paths share the roots' detection errors and their common edges, and relations created
in the same epoch share detection errors. A Kalman/information-form fusion would count
the shared errors twice and report a variance below the truth. They are therefore
fused by **covariance intersection** (Julier & Uhlmann 1997),
``P⁻¹ = ω P₁⁻¹ + (1 − ω) P₂⁻¹``, which is consistent for *any* unknown
cross-correlation; ``ω`` minimises ``det P`` on a grid (any ``ω`` is consistent, the
grid only affects tightness). Longer paths and edges within one hop layer are not used:
they add error and more correlation.

Contradictions. Before two path estimates are fused their difference is gated:
``Cov(e₁ − e₂) = P₁ + P₂ − C − Cᵀ ⪯ 2 (P₁ + P₂)`` for any cross-covariance ``C``, so
``d² = δᵀ (2 (P₁ + P₂))⁻¹ δ`` above the χ² quantile means the cycle's relations cannot
all hold (an object moved unseen). That raises :class:`ContradictionError` naming the
anchor and the relations; no fused pose is returned.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import networkx as nx
import numpy as np
from scipy.stats import chi2

from anchoring.poses import GROUPS, Group, PoseEstimate, Space, propagate

#: Edge attribute key holding the Relation of an edge.
RELATION = "relation"
#: Number of ω values tried by covariance intersection.
CI_GRID = 41


class RelationError(ValueError):
    """A relation or a net operation is refused; the message names the cause."""


class ContradictionError(RelationError):
    """Relations of a cycle disagree beyond the gate (an object moved unseen)."""

    def __init__(self, symbol: str, sources: tuple[str, ...], distance: float) -> None:
        super().__init__(
            f"estimates of {symbol!r} through relations with "
            f"{', '.join(repr(s) for s in sources)} contradict each other "
            f"(Mahalanobis d² = {distance:.1f}); an object moved unseen: re-detect it "
            "and drop its relations (RelationNet.unseen_movement)"
        )
        self.symbol = symbol
        self.sources = sources
        self.distance = distance


@dataclass(frozen=True, slots=True, eq=False)
class Reanchoring:
    """Absolute poses derived through relations for one pose epoch (stored as arrays).

    Attributes:
        space: The pose space of every pose here.
        epoch: The pose epoch of the roots.
        time: The latest root time (the derived poses are as recent as their roots).
        symbols: The derived anchors, in breadth-first order.
        means: Their means, ``(n, 3)`` or ``(n, 4, 4)``.
        covs: Their covariances, ``(n, d, d)``.
        hops: Relations on the shortest path from a root, ``(n,)``.
        parents: For each derived anchor, the anchors its fused estimates came from.
    """

    space: Space
    epoch: int
    time: float
    symbols: tuple[str, ...]
    means: np.ndarray
    covs: np.ndarray
    hops: np.ndarray
    parents: tuple[tuple[str, ...], ...]

    def __post_init__(self) -> None:
        n = len(self.symbols)
        if len(self.means) != n or len(self.covs) != n or len(self.hops) != n:
            raise ValueError("symbols, means, covs and hops must have the same length")
        if len(self.parents) != n:
            raise ValueError("every derived anchor needs its parents")

    def index(self, symbol: str) -> int:
        """Return the row of ``symbol``; raise ``KeyError`` if it was not derived."""
        return self.symbols.index(symbol)

    def estimate(self, symbol: str) -> PoseEstimate:
        """Return the derived pose of ``symbol`` as a validated value.

        Args:
            symbol: A derived anchor.

        Returns:
            Its :class:`PoseEstimate` with ``source="derived"``.

        Raises:
            KeyError: If ``symbol`` was not derived.
        """
        row = self.symbols.index(symbol)
        return PoseEstimate(
            symbol, self.means[row], self.covs[row], self.epoch, self.time, "derived"
        )


def edge_arrays(
    graph: nx.Graph, pairs: list[tuple[str, str]], group: Group
) -> tuple[np.ndarray, np.ndarray]:
    """Return the relations ``γρ(p, c)`` of ``(p, c)`` pairs as stacked arrays.

    Edges stored in the other direction are inverted in one batch:
    ``γρ(p, c) = γρ(c, p)⁻¹`` with ``Σ = J Σ Jᵀ``.

    Args:
        graph: The relation graph.
        pairs: ``(reference, target)`` symbol pairs joined by an edge.
        group: The pose space operations.

    Returns:
        ``(means, covs)`` stacked along the first axis.
    """
    rels = [graph.adj[p][c][RELATION] for p, c in pairs]
    means = np.stack([r.mean for r in rels])
    covs = np.stack([r.cov for r in rels])
    flip = np.array([r.reference != p for r, (p, _) in zip(rels, pairs, strict=True)])
    if flip.any():
        inv, jac = group.inverse(means[flip])  # γρ(b, a) = γρ(a, b)⁻¹
        means[flip] = inv
        covs[flip] = propagate([jac], [covs[flip]])  # Σ' = J Σ Jᵀ
    return means, covs


def covariance_intersection(
    x1: np.ndarray, p1: np.ndarray, x2: np.ndarray, p2: np.ndarray, group: Group
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fuse batches of estimates of unknown correlation by covariance intersection.

    Args:
        x1: First means, ``(k, 3)`` or ``(k, 4, 4)``.
        p1: First covariances, ``(k, d, d)``.
        x2: Second means.
        p2: Second covariances.
        group: The pose space operations.

    Returns:
        ``(x, P, d2)``: fused means and covariances, and the gate distance
        ``d² = δᵀ (2 (P₁ + P₂))⁻¹ δ`` of each pair.
    """
    delta = group.difference(x1, x2)  # x2 = x1 ⊞ δ, fused in x1's tangent space
    gate_cov = 2.0 * (p1 + p2)  # ⪰ Cov(e1 − e2) whatever the correlation
    scaled = np.linalg.solve(gate_cov, delta[..., None])[..., 0]
    d2 = np.einsum("ki,ki->k", delta, scaled)  # d² = δᵀ (2 (P₁ + P₂))⁻¹ δ
    i1, i2 = np.linalg.inv(p1), np.linalg.inv(p2)
    omega = np.linspace(0.0, 1.0, CI_GRID)[None, :, None, None]
    info = omega * i1[:, None] + (1.0 - omega) * i2[:, None]  # ω P₁⁻¹ + (1−ω) P₂⁻¹
    best = np.argmax(np.linalg.slogdet(info)[1], axis=1)  # min det P = max det P⁻¹
    w = np.linspace(0.0, 1.0, CI_GRID)[best][:, None, None]
    info_best = w * i1 + (1.0 - w) * i2
    cov = np.linalg.inv(info_best)  # P = (ω P₁⁻¹ + (1−ω) P₂⁻¹)⁻¹
    cov = 0.5 * (cov + np.swapaxes(cov, -1, -2))
    step = np.einsum("kij,kj->ki", cov, np.einsum("kij,kj->ki", (1.0 - w) * i2, delta))
    return group.retract(x1, step), cov, d2  # x = P (ω P₁⁻¹·0 + (1−ω) P₂⁻¹ δ) ⊞ x1


def reanchor(
    graph: nx.Graph,
    roots: Mapping[str, PoseEstimate],
    gate_probability: float | None = 0.999,
) -> Reanchoring:
    """Derive the absolute pose of every anchor reachable from the roots.

    Args:
        graph: The relation graph (nodes are anchor symbols).
        roots: The anchors grounded directly in the current pose epoch, by symbol.
        gate_probability: χ² probability beyond which path estimates contradict;
            ``None`` disables the gate (only for predicting covariances, whose
            values do not depend on the means agreeing).

    Returns:
        The derived poses of the non-root anchors reachable from the roots.

    Raises:
        RelationError: If roots are missing from the graph, or mix epochs or spaces.
        ContradictionError: If two paths to one anchor disagree beyond the gate.
    """
    if not roots:
        raise RelationError("re-anchoring needs at least one grounded anchor")
    estimates = list(roots.values())
    space, epoch = estimates[0].space, estimates[0].epoch
    for est in estimates:
        if est.space is not space or est.epoch != epoch:
            raise RelationError(
                f"roots mix pose spaces or epochs ({est.symbol}: {est.space.value}, "
                f"epoch {est.epoch}; expected {space.value}, epoch {epoch})"
            )
        if est.symbol not in graph:
            raise RelationError(f"root {est.symbol!r} is not in the relation net")
    group = GROUPS[space]
    threshold = np.inf
    if gate_probability is not None:
        threshold = chi2.ppf(gate_probability, group.dim)
    means = {s: e.mean for s, e in roots.items()}
    covs = {s: e.cov for s, e in roots.items()}
    out_symbols: list[str] = []
    out_means: list[np.ndarray] = []
    out_covs: list[np.ndarray] = []
    out_hops: list[int] = []
    out_parents: list[tuple[str, ...]] = []
    layers = nx.bfs_layers(graph, list(roots))
    previous = set(next(layers))
    for hop, layer in enumerate(layers, start=1):
        pairs = [(p, c) for c in layer for p in graph.adj[c] if p in previous]
        rel_means, rel_covs = edge_arrays(graph, pairs, group)
        parent_means = np.stack([means[p] for p, _ in pairs])
        parent_covs = np.stack([covs[p] for p, _ in pairs])
        cand, j_p, j_r = group.compose(parent_means, rel_means)  # x_c = x_p ⊕ γρ(p, c)
        cand_cov = propagate([j_p, j_r], [parent_covs, rel_covs])  # J Σ Jᵀ + J Σρ Jᵀ
        # pairs are grouped by child; fold the 2nd, 3rd, ... estimate into the first.
        children = [c for _, c in pairs]
        first = np.array(
            [i for i, c in enumerate(children) if i == 0 or children[i - 1] != c]
        )
        counts = np.diff(np.append(first, len(pairs)))
        fused, fused_cov = cand[first].copy(), cand_cov[first].copy()
        for extra in range(1, int(counts.max())):
            rows = np.flatnonzero(counts > extra)
            idx = first[rows] + extra
            x, p, d2 = covariance_intersection(
                fused[rows], fused_cov[rows], cand[idx], cand_cov[idx], group
            )
            bad = np.flatnonzero(d2 > threshold)
            if bad.size:
                row = rows[bad[0]]
                child = children[first[row]]
                raise ContradictionError(
                    child,
                    (pairs[first[row]][0], pairs[first[row] + extra][0]),
                    float(d2[bad[0]]),
                )
            fused[rows], fused_cov[rows] = x, p
        for row, start in enumerate(first):
            child = children[start]
            means[child], covs[child] = fused[row], fused_cov[row]
            out_symbols.append(child)
            out_hops.append(hop)
            out_parents.append(tuple(p for p, _ in pairs[start : start + counts[row]]))
        out_means.append(fused)
        out_covs.append(fused_cov)
        previous = set(layer)
    dim = group.dim
    empty_means = np.empty((0, *group.mean_shape))
    return Reanchoring(
        space=space,
        epoch=epoch,
        time=max(e.time for e in estimates),
        symbols=tuple(out_symbols),
        means=np.concatenate(out_means) if out_means else empty_means,
        covs=np.concatenate(out_covs) if out_covs else np.empty((0, dim, dim)),
        hops=np.array(out_hops, dtype=int),
        parents=tuple(out_parents),
    )
