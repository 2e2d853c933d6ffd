"""Re-anchoring through a net of relations: multi-hop composition and path fusion.

Pure functions over the networkx graph that :class:`anchoring.relations.net.RelationNet`
wraps (edge attribute :data:`RELATION` holds a :class:`Relation`, stored once in one
direction). :func:`compile_graph` turns the graph into flat arrays with every relation
in both directions (``γρ(b, a) = γρ(a, b)⁻¹``, covariance ``J Σ Jᵀ``), which the net
caches until its edges change.

Composition. A breadth-first search from the anchors grounded in this pose epoch (the
roots) gives every reachable anchor a hop count and a tree parent. Its pose along the
tree path is ``x_root ⊕ ρ₁ ⊕ … ⊕ ρ_k`` with first-order covariance; the path
compositions are computed by pointer jumping, ``⌈log₂ k⌉`` vectorised rounds for the
whole net (re-anchoring 1000 objects is a handful of array operations, not 1000 small
ones; see :mod:`anchoring.relations.tree`, whose SE(2) path uses path sums).

Several paths. An anchor at hop ``k`` with several neighbours at hop ``k − 1`` gets one
estimate through each (``x_p ⊕ γρ(p, c)``, with ``x_p`` the parent's tree-path pose).
They share errors, so they are fused by covariance intersection
(:mod:`anchoring.relations.fusion`, which says why). Fused poses are not propagated
further (descendants use tree paths), and longer paths and edges within one hop layer
are not used: each would add error and more correlation, and the fusion would have to
run hop by hop.

Contradictions. Before path estimates are fused, each is gated against the first
(``d² = δᵀ (2 (P₁ + P₂))⁻¹ δ``, a bound that holds whatever their correlation): above the
χ² quantile, the cycle's relations cannot all hold (an object moved unseen). That raises
:class:`ContradictionError` naming the anchor and the relations; no fused pose is
returned.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from anchoring.kalman import gate_threshold
from anchoring.poses import (
    GROUPS,
    Group,
    PoseEstimate,
    Space,
    propagate,
)
from anchoring.relations.errors import ContradictionError, RelationError
from anchoring.relations.fusion import fuse_paths
from anchoring.relations.tree import se2_tree_estimates, tree_estimates

#: Edge attribute key holding the Relation of an edge.
RELATION = "relation"


@dataclass(frozen=True, slots=True, eq=False)
class EdgeTable:
    """A relation graph flattened into arrays, every relation in both directions.

    Attributes:
        space: The pose space of every relation.
        symbols: Node symbols; node ``i`` is ``symbols[i]``.
        src: Reference node of each directed relation, ``(2E,)``.
        dst: Target node of each directed relation, ``(2E,)``.
        means: ``γρ(src, dst)``, ``(2E, 3)`` or ``(2E, 4, 4)``.
        covs: Their covariances, ``(2E, d, d)``.
        edge_ids: Sparse ``n x n`` matrix holding ``row + 1`` of the directed
            relation ``(i, j)``; also the adjacency of the breadth-first search.
    """

    space: Space
    symbols: tuple[str, ...]
    src: np.ndarray
    dst: np.ndarray
    means: np.ndarray
    covs: np.ndarray
    edge_ids: csr_matrix
    index: dict[str, int] = field(init=False, repr=False)
    names: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", {s: i for i, s in enumerate(self.symbols)})
        object.__setattr__(self, "names", np.array(self.symbols, dtype=object))


def compile_graph(graph: nx.Graph, space: Space = Space.SE2) -> EdgeTable:
    """Flatten a relation graph into an :class:`EdgeTable`.

    Args:
        graph: Nodes are anchor symbols; each edge holds a :class:`Relation` under
            :data:`RELATION`.
        space: The pose space to assume when the graph has no edges.

    Returns:
        The table.

    Raises:
        RelationError: If the relations mix pose spaces.
    """
    symbols = tuple(graph.nodes)
    index = {s: i for i, s in enumerate(symbols)}
    rels = [data[RELATION] for _, _, data in graph.edges(data=True)]
    if rels:
        space = rels[0].space
    group = GROUPS[space]
    if any(r.space is not space for r in rels):
        raise RelationError("the relation net mixes se2 and se3 relations")
    n_e = len(rels)
    fwd_src = np.fromiter((index[r.reference] for r in rels), int, n_e)
    fwd_dst = np.fromiter((index[r.target] for r in rels), int, n_e)
    if rels:
        fwd_mean = np.stack([r.mean for r in rels])
        fwd_cov = np.stack([r.cov for r in rels])
        inv, jac = group.inverse(fwd_mean)  # γρ(b, a) = γρ(a, b)⁻¹
        inv_cov = propagate([jac], [fwd_cov])  # Σ' = J⊖ Σ J⊖ᵀ
    else:
        fwd_mean = inv = np.empty((0, *group.mean_shape))
        fwd_cov = inv_cov = np.empty((0, group.dim, group.dim))
    src = np.concatenate([fwd_src, fwd_dst])
    dst = np.concatenate([fwd_dst, fwd_src])
    edge_ids = csr_matrix(
        (np.arange(1, 2 * n_e + 1), (src, dst)), shape=(len(symbols), len(symbols))
    )
    return EdgeTable(
        space,
        symbols,
        src,
        dst,
        np.concatenate([fwd_mean, inv]),
        np.concatenate([fwd_cov, inv_cov]),
        edge_ids,
    )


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
        parent_ptr: Anchor ``i`` was fused from ``parent_symbols[ptr[i]:ptr[i+1]]``.
        parent_symbols: The anchors each derived anchor's path estimates came from.
    """

    space: Space
    epoch: int
    time: float
    symbols: tuple[str, ...]
    means: np.ndarray
    covs: np.ndarray
    hops: np.ndarray
    parent_ptr: np.ndarray
    parent_symbols: tuple[str, ...]
    _rows: dict[str, int] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        n = len(self.symbols)
        if len(self.means) != n or len(self.covs) != n or len(self.hops) != n:
            raise ValueError("symbols, means, covs and hops must have the same length")
        if len(self.parent_ptr) != n + 1:
            raise ValueError("parent_ptr needs one entry per derived anchor, plus one")

    @property
    def rows(self) -> dict[str, int]:
        """Return symbol -> row, built on first use (re-anchoring itself needs none)."""
        rows = self._rows
        if rows is None:
            rows = {s: i for i, s in enumerate(self.symbols)}
            object.__setattr__(self, "_rows", rows)
        return rows

    def __contains__(self, symbol: object) -> bool:
        """Return whether ``symbol`` was derived."""
        return symbol in self.rows

    def index(self, symbol: str) -> int:
        """Return the row of ``symbol``; raise ``KeyError`` if it was not derived."""
        return self.rows[symbol]

    def parents_of(self, symbol: str) -> tuple[str, ...]:
        """Return the anchors whose path estimates of ``symbol`` were fused."""
        row = self.rows[symbol]
        return self.parent_symbols[self.parent_ptr[row] : self.parent_ptr[row + 1]]

    def estimate(self, symbol: str) -> PoseEstimate:
        """Return the derived pose of ``symbol`` as a validated value.

        Args:
            symbol: A derived anchor.

        Returns:
            Its :class:`PoseEstimate` with ``source="derived"``.

        Raises:
            KeyError: If ``symbol`` was not derived.
        """
        row = self.rows[symbol]
        return PoseEstimate(
            symbol, self.means[row], self.covs[row], self.epoch, self.time, "derived"
        )


def reanchor(
    table: EdgeTable | nx.Graph,
    roots: Mapping[str, PoseEstimate],
    gate_probability: float | None = 0.999,
) -> Reanchoring:
    """Derive the absolute pose of every anchor reachable from the roots.

    Args:
        table: The compiled relation graph (a networkx graph is compiled first).
        roots: The anchors grounded directly in the current pose epoch, by symbol.
        gate_probability: χ² probability beyond which path estimates contradict;
            ``None`` disables the gate (only for predicting covariances, whose
            values do not depend on the means agreeing).

    Returns:
        The derived poses of the non-root anchors reachable from the roots.

    Raises:
        RelationError: If roots are missing from the graph, or mix epochs or spaces.
        ContradictionError: If two paths to one anchor disagree beyond the gate.
        ValueError: If ``gate_probability`` is not in ``(0, 1)``.
    """
    if not roots:
        raise RelationError("re-anchoring needs at least one grounded anchor")
    estimates = list(roots.values())
    space, epoch = estimates[0].space, estimates[0].epoch
    if isinstance(table, nx.Graph):
        table = compile_graph(table, space)
    _check_roots(table, estimates)
    group = GROUPS[space]
    threshold = np.inf
    if gate_probability is not None:
        threshold = gate_threshold(gate_probability, group.dim)
    n = len(table.symbols)
    nodes = np.arange(n)
    root_idx = np.array([table.index[s] for s in roots])
    # Multi-source breadth-first search in C: hop count and tree parent of each node.
    dist, pred = shortest_path(
        table.edge_ids,
        directed=True,
        unweighted=True,
        indices=root_idx,
        return_predecessors=True,
    )
    nearest = dist.argmin(axis=0)
    hops, parent = dist[nearest, nodes], pred[nearest, nodes]
    derived = np.flatnonzero(np.isfinite(hops) & (hops > 0))
    derived = derived[np.argsort(hops[derived], kind="stable")]
    all_means = np.empty((n, *group.mean_shape))
    all_covs = np.empty((n, group.dim, group.dim))
    all_means[root_idx] = np.stack([e.mean for e in estimates])
    all_covs[root_idx] = np.stack([e.cov for e in estimates])
    if derived.size:
        _tree_poses(table, space, parent, derived, all_means, all_covs)
    forward, children = _fuse_parallel_paths(
        table, group, hops, threshold, all_means, all_covs
    )
    # the relations each derived node was fused from, in the order of `derived`
    rank = np.empty(n, dtype=int)
    rank[derived] = np.arange(len(derived))
    by_child = forward[np.argsort(rank[children], kind="stable")]
    per_child = np.bincount(rank[table.dst[by_child]], minlength=len(derived))
    names = table.names
    return Reanchoring(
        space=space,
        epoch=epoch,
        time=max(e.time for e in estimates),
        symbols=tuple(names[derived]),
        means=all_means[derived],
        covs=all_covs[derived],
        hops=hops[derived].astype(int),
        parent_ptr=np.concatenate([[0], np.cumsum(per_child)]),
        parent_symbols=tuple(names[table.src[by_child]]),
    )


def _check_roots(table: EdgeTable, estimates: list[PoseEstimate]) -> None:
    """Check that the roots share one space and epoch and are nodes of the net.

    Raises:
        RelationError: If they do not, or the net's relations are of another space.
    """
    space, epoch = estimates[0].space, estimates[0].epoch
    for est in estimates:
        if est.space is not space or est.epoch != epoch:
            raise RelationError(
                f"roots mix pose spaces or epochs ({est.symbol}: {est.space.value}, "
                f"epoch {est.epoch}; expected {space.value}, epoch {epoch})"
            )
        if est.symbol not in table.index:
            raise RelationError(f"root {est.symbol!r} is not in the relation net")
    if len(table.src) and table.space is not space:
        raise RelationError(
            f"roots are {space.value} but the relations are {table.space.value}"
        )


def _tree_poses(
    table: EdgeTable,
    space: Space,
    parent: np.ndarray,
    derived: np.ndarray,
    all_means: np.ndarray,
    all_covs: np.ndarray,
) -> None:
    """Write the tree-path pose of every derived node into ``all_means``/``all_covs``.

    ``derived`` is sorted by hop count; the roots' rows must already be filled.
    """
    n = len(table.symbols)
    pos = np.full(n, -1)
    pos[derived] = np.arange(len(derived))
    edge = np.asarray(table.edge_ids[parent[derived], derived]).ravel() - 1
    parent_pos = pos[parent[derived]]  # -1 where the parent is a root
    roots_of = _roots_of(parent, derived, parent_pos)
    args = (
        table.means[edge],  # γρ(parent, node)
        table.covs[edge],
        parent_pos,
        all_means[roots_of],
        all_covs[roots_of],
    )
    if space is Space.SE2:
        means, covs = se2_tree_estimates(*args)
    else:
        means, covs = tree_estimates(GROUPS[space], *args)
    all_means[derived], all_covs[derived] = means, covs


def _fuse_parallel_paths(
    table: EdgeTable,
    group: Group,
    hops: np.ndarray,
    threshold: float,
    all_means: np.ndarray,
    all_covs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Fuse the shortest paths into nodes with several parents, in place.

    Args:
        table: The compiled relation graph.
        group: The pose group of the roots (and of the relations).
        hops: Hop count of each node from its nearest root (``inf``: unreachable).
        threshold: The χ² gate on the disagreement of two paths.
        all_means: Every node's mean (tree-path estimates); fused rows replaced.
        all_covs: Every node's covariance, likewise.

    Returns:
        ``(forward, children)``: the relations from hop k − 1 to hop k, grouped by
        child, and the child of each.

    Raises:
        ContradictionError: If a node's paths disagree beyond the gate.
    """
    # Relations from hop k − 1 to hop k, grouped by child: every shortest-path parent.
    src_hop, dst_hop = hops[table.src], hops[table.dst]
    forward = np.flatnonzero(np.isfinite(dst_hop) & (dst_hop == src_hop + 1))
    forward = forward[np.argsort(table.dst[forward], kind="stable")]
    children = table.dst[forward]
    starts = np.flatnonzero(np.diff(children, prepend=-1))
    counts = np.diff(np.append(starts, len(forward)))
    multi = np.repeat(counts > 1, counts)
    if multi.any():
        edges, kids = forward[multi], children[multi]
        parents = table.src[edges]
        cand, cand_cov = group.compose_gaussian(
            all_means[parents], all_covs[parents], table.means[edges], table.covs[edges]
        )  # x_c = x_p ⊕ γρ(p, c), Σ_c = J_p Σ_p J_pᵀ + J_ρ Σ_ρ J_ρᵀ, each parent p
        group_starts = np.flatnonzero(np.diff(kids, prepend=-1))
        fused, fused_cov, d2 = fuse_paths(cand, cand_cov, group_starts, group)
        bad = np.flatnonzero(d2 > threshold)
        if bad.size:
            child = kids[bad[0]]
            sources = tuple(table.symbols[p] for p in parents[kids == child])
            raise ContradictionError(table.symbols[child], sources, float(d2[bad[0]]))
        all_means[kids[group_starts]] = fused
        all_covs[kids[group_starts]] = fused_cov
    return forward, children


def _roots_of(
    parent: np.ndarray, derived: np.ndarray, parent_pos: np.ndarray
) -> np.ndarray:
    """Return the root node of every derived node's tree path (pointer jumping)."""
    top = parent[derived].copy()  # node ids; jump while the parent is not a root
    anc = parent_pos.copy()
    while True:
        active = np.flatnonzero(anc >= 0)
        if not active.size:
            return top
        up = anc[active]
        top[active], anc[active] = top[up], anc[up]
