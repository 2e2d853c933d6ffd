"""The relation net: anchors (by symbol) joined by relative anchors, over pose epochs.

A small typed facade over a networkx graph, so the executor can feed it from anchors:
it calls :meth:`RelationNet.ground` with a :class:`PoseEstimate` for every detection,
:meth:`RelationNet.robot_moved` when the robot moves, :meth:`RelationNet.picked` /
:meth:`RelationNet.placed` around manipulation, :meth:`RelationNet.refine` for an
eye-in-hand observation and :meth:`RelationNet.unseen_movement` on a failed grasp.

Invalidation rules (Section II-B of the relative-anchors paper):

* robot moved: every absolute anchor becomes obsolete (kept only as the last known
  pose), every relation is kept;
* object manipulated (picked): its absolute anchor and all its relations are deleted;
  when placed, its pose comes from the end effector and new relations are created to
  the anchors grounded directly in this epoch;
* unseen movement: a detection contradicting the derived pose beyond the χ² gate,
  an eye-in-hand observation contradicting the relation, or a failed grasp
  (:meth:`RelationNet.unseen_movement`) deletes that object's relations;
* eye-in-hand observation within the gate: fused into the relation, so its variance
  shrinks and anchors derived through it grow more accurate with use.

Example (the paper's Fig. 2: relate cart and holder, move, re-detect the cart):

>>> cov = np.diag([0.000225, 0.0004, 0.0015])
>>> net = RelationNet()
>>> _ = net.ground(PoseEstimate("cart", np.array([0.6, -0.8, 1.571]), cov, epoch=0))
>>> _ = net.ground(PoseEstimate("holder", np.array([1.6, -0.2, 0.087]), cov, epoch=0))
>>> epoch = net.robot_moved()
>>> net.estimate("holder") is None
True
>>> report = net.ground(PoseEstimate("cart", np.array([0.6, -0.8, 1.571]), cov, epoch))
>>> report.derived
('holder',)
>>> (np.round(net.estimate("holder").mean, 3) + 0.0).tolist()
[1.6, -0.2, 0.087]
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from anchoring.poses import GROUPS, PoseEstimate, Space, check_covariance, check_mean
from anchoring.relations.errors import ContradictionError, RelationError
from anchoring.relations.reanchor import (
    RELATION,
    EdgeTable,
    Reanchoring,
    compile_graph,
    reanchor,
)
from anchoring.relations.relation import (
    NetConfig,
    Relation,
    fuse_relation,
    relation_from,
)


@dataclass(frozen=True, slots=True)
class GroundReport:
    """What grounding one anchor changed in the net.

    Attributes:
        symbol: The grounded anchor.
        moved_unseen: Whether its derived pose was contradicted (relations dropped).
        distance: Mahalanobis ``d²`` between detection and derived pose, if derived.
        dropped: The relations deleted, as ``(reference, target)`` pairs.
        created: The relations created or refined to other directly grounded anchors.
        derived: The anchors whose pose the grounding leaves derived through relations.
    """

    symbol: str
    moved_unseen: bool
    distance: float | None
    dropped: tuple[tuple[str, str], ...]
    created: tuple[Relation, ...]
    derived: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class RefineReport:
    """The outcome of an eye-in-hand observation of a relation.

    Attributes:
        accepted: Whether it was within the gate and fused into the relation.
        distance: The innovation's Mahalanobis ``d²``.
        relation: The refined relation, or ``None`` if it was deleted.
    """

    accepted: bool
    distance: float
    relation: Relation | None


class RelationNet:
    """Anchors joined by relative anchors, re-anchored by composition over epochs."""

    def __init__(self, config: NetConfig | None = None) -> None:
        """Create an empty net at pose epoch 0.

        Args:
            config: Gates and Eq. 1 tolerances; defaults to :class:`NetConfig`.
        """
        self.config = config or NetConfig()
        self._graph = nx.Graph()
        self._epoch = 0
        self._grounded: dict[str, PoseEstimate] = {}
        self._derived: Reanchoring | None = None
        self._table: EdgeTable | None = None  # compiled graph, None when stale
        # Last known poses: grounded ones, or the Reanchoring they were derived in
        # (kept as arrays, so that a robot move costs no per-anchor work).
        self._last: dict[str, PoseEstimate | Reanchoring] = {}

    @property
    def epoch(self) -> int:
        """Return the current robot pose epoch."""
        return self._epoch

    @property
    def graph(self) -> nx.Graph:
        """Return a read-only view of the graph (for queries and drawing)."""
        return nx.graphviews.generic_graph_view(self._graph)

    @property
    def table(self) -> EdgeTable:
        """Return the graph compiled to arrays (cached until the graph changes)."""
        if self._table is None:
            grounded = list(self._grounded.values())
            space = grounded[0].space if grounded else Space.SE2
            self._table = compile_graph(self._graph, space)
        return self._table

    @property
    def symbols(self) -> tuple[str, ...]:
        """Return every anchor symbol the net knows, sorted."""
        return tuple(sorted(self._graph.nodes))

    def relation(self, reference: str, target: str) -> Relation:
        """Return ``γρ(reference, target)``, inverting the stored edge if needed.

        Raises:
            KeyError: If the two anchors are not related.
        """
        if not self._graph.has_edge(reference, target):
            raise KeyError(f"no relation between {reference!r} and {target!r}")
        rel: Relation = self._graph.adj[reference][target][RELATION]
        return rel if rel.reference == reference else rel.inverse()

    def relations_of(self, symbol: str) -> tuple[Relation, ...]:
        """Return the relations of ``symbol``, each read from ``symbol``'s frame."""
        if symbol not in self._graph:
            return ()
        return tuple(self.relation(symbol, other) for other in self._graph.adj[symbol])

    def estimate(self, symbol: str) -> PoseEstimate | None:
        """Return the current absolute pose of ``symbol``, or ``None`` if obsolete.

        Directly grounded anchors come first; otherwise the pose derived through
        relations in this epoch.
        """
        if symbol in self._grounded:
            return self._grounded[symbol]
        if self._derived is not None and symbol in self._derived:
            return self._derived.estimate(symbol)
        return None

    def last_known(self, symbol: str) -> PoseEstimate | None:
        """Return the most recent absolute pose of ``symbol``, obsolete or not."""
        current = self.estimate(symbol)
        if current is not None:
            return current
        last = self._last.get(symbol)
        return last.estimate(symbol) if isinstance(last, Reanchoring) else last

    @property
    def reanchoring(self) -> Reanchoring | None:
        """Return the poses derived in this epoch as arrays (``None`` if none)."""
        return self._derived

    def robot_moved(self) -> int:
        """Start a new pose epoch: absolute anchors become obsolete, relations stay.

        Returns:
            The new epoch.
        """
        if self._derived is not None:
            self._last.update(dict.fromkeys(self._derived.symbols, self._derived))
        self._last.update(self._grounded)
        self._grounded.clear()
        self._derived = None
        self._epoch += 1
        return self._epoch

    def ground(self, estimate: PoseEstimate, link: bool = True) -> GroundReport:
        """Ground an anchor directly, relate it and re-anchor everything related.

        Args:
            estimate: A detected or placed pose of the current epoch.
            link: Whether to create relations to the other anchors grounded directly
                in this epoch (fused into an existing relation if there is one).
                Ignored when ``symbol`` is already grounded in this epoch: its
                estimate is replaced, its relations are not made again.

        Returns:
            What changed.

        Raises:
            RelationError: If the estimate is derived, of another epoch, or of
                another pose space than the net's.
            ContradictionError: If re-anchoring finds contradictory cycles; the
                estimate stays grounded and no derived pose is kept.
        """
        if estimate.source == "derived":
            raise RelationError("ground() takes detected or placed poses, not derived")
        if estimate.epoch != self._epoch:
            raise RelationError(
                f"{estimate.symbol!r} was grounded in epoch {estimate.epoch} but the "
                f"net is in epoch {self._epoch}; call robot_moved() when it moves"
            )
        self._check_space(estimate)
        symbol = estimate.symbol
        if symbol not in self._graph:
            self._graph.add_node(symbol)
            self._table = None
        distance, moved = None, False
        dropped: tuple[tuple[str, str], ...] = ()
        if symbol in self._grounded:
            # Grounded again in the same epoch (tracking): the relations made from
            # the earlier detection stay; relating again would reuse the partners'
            # detection errors.
            link = False
        derived = self.estimate(symbol) if symbol not in self._grounded else None
        if derived is not None and estimate.source == "detected":
            # A placed object moved on purpose; only a detection can reveal an
            # unseen movement.
            group = GROUPS[estimate.space]
            nu = group.difference(derived.mean, estimate.mean)
            s = derived.cov + estimate.cov  # independent: detection vs net
            distance = float(nu @ np.linalg.solve(s, nu))
            if distance > self.config.gate(estimate.space):
                moved = True
                dropped = self._drop_relations(symbol)
        self._grounded[symbol] = estimate
        created: list[Relation] = []
        try:
            if link:
                for other, other_est in self._grounded.items():
                    if other != symbol:
                        created.append(self._add_relation(other_est, estimate))
        finally:
            self._refresh()
        derived_now = self._derived.symbols if self._derived else ()
        return GroundReport(
            symbol, moved, distance, dropped, tuple(created), derived_now
        )

    def placed(self, estimate: PoseEstimate) -> GroundReport:
        """Re-anchor a manipulated object put down, its pose from the end effector.

        Args:
            estimate: The placed pose (``source="placed"``) of the current epoch.

        Returns:
            What changed (new relations to the directly grounded anchors).

        Raises:
            RelationError: If the estimate is not marked ``"placed"``.
        """
        if estimate.source != "placed":
            raise RelationError(
                f"placed() takes a pose from the end effector (source 'placed'), "
                f"got {estimate.source!r}"
            )
        self._drop_relations(estimate.symbol)
        return self.ground(estimate)

    def picked(self, symbol: str) -> tuple[tuple[str, str], ...]:
        """Invalidate an object the manipulator moves: anchor and relations deleted.

        Returns:
            The relations deleted.
        """
        self._grounded.pop(symbol, None)
        self._last.pop(symbol, None)
        dropped = self._drop_relations(symbol)
        self._refresh()
        return dropped

    def unseen_movement(self, symbol: str) -> tuple[tuple[str, str], ...]:
        """Record that ``symbol`` moved unseen (e.g. a failed grasp): drop relations.

        Its absolute anchor is deleted too, so it must be re-detected.

        Returns:
            The relations deleted.
        """
        return self.picked(symbol)

    def link(self, reference: str, target: str) -> Relation:
        """Relate two anchors grounded directly in this epoch (or refine their edge).

        Raises:
            RelationError: If either is not grounded directly in this epoch, or they
                are already related from this epoch's detections.
            ContradictionError: If the new relation contradicts the stored one.
        """
        for symbol in (reference, target):
            if symbol not in self._grounded:
                raise RelationError(
                    f"{symbol!r} is not grounded directly in epoch {self._epoch}"
                )
        rel = self._add_relation(self._grounded[reference], self._grounded[target])
        self._refresh()
        return rel

    def refine(
        self,
        reference: str,
        target: str,
        observed: np.ndarray,
        noise: np.ndarray,
        time: float,
    ) -> RefineReport:
        """Fuse an eye-in-hand observation of ``target`` in ``reference``'s frame.

        Within the gate the relation is refined (its covariance shrinks). Beyond it
        the target moved unseen: its relations are deleted.

        Args:
            reference: The frame anchor.
            target: The observed anchor.
            observed: The observed relative pose.
            noise: Its covariance, independent of the relation's error.
            time: The observation time.

        Returns:
            Whether the observation was accepted, and the refined relation.

        Raises:
            KeyError: If the two are not related.
        """
        rel = self.relation(reference, target)
        observed = check_mean(observed, "eye-in-hand observation")
        noise = check_covariance(noise, GROUPS[rel.space].dim, "eye-in-hand noise")
        mean, cov, d2 = fuse_relation(rel.mean, rel.cov, observed, noise, rel.space)
        if float(d2) > self.config.gate(rel.space):
            self.unseen_movement(target)
            return RefineReport(False, float(d2), None)
        prob = self.config.requirement(rel.space).accuracy(cov)
        refined = Relation(
            reference,
            target,
            mean,
            cov,
            rel.epoch,
            max(rel.time, float(time)),
            prob,
            rel.observations + 1,
        )
        self._graph.add_edge(reference, target, **{RELATION: refined})
        self._table = None
        self._refresh()
        return RefineReport(True, float(d2), refined)

    def add_relation(self, relation: Relation) -> None:
        """Insert a relation made elsewhere (restored from storage, or built in bulk).

        It replaces any relation between the same two anchors; anchors grounded in
        this epoch are re-anchored afterwards.

        Args:
            relation: The relation, e.g. from :func:`relation_from`.
        """
        ends = (relation.reference, relation.target)
        self._graph.add_edge(*ends, **{RELATION: relation})
        self._table = None
        self._refresh()

    def _add_relation(self, a: PoseEstimate, b: PoseEstimate) -> Relation:
        """Create ``γρ(a, b)``; fuse it into an existing edge, gated."""
        new = relation_from(a, b, self.config)
        self._table = None
        if not self._graph.has_edge(a.symbol, b.symbol):
            self._graph.add_edge(a.symbol, b.symbol, **{RELATION: new})
            return new
        old = self.relation(a.symbol, b.symbol)
        if old.epoch == self._epoch:
            raise RelationError(
                f"{a.symbol!r} and {b.symbol!r} are already related from detections "
                f"of epoch {self._epoch}; relating them again would count those "
                "detection errors twice"
            )
        mean, cov, d2 = fuse_relation(old.mean, old.cov, new.mean, new.cov, new.space)
        if float(d2) > self.config.gate(new.space):
            raise ContradictionError(b.symbol, (a.symbol,), float(d2))
        prob = self.config.requirement(new.space).accuracy(cov)
        fused = Relation(
            a.symbol,
            b.symbol,
            mean,
            cov,
            new.epoch,
            new.time,
            prob,
            old.observations + 1,
        )
        self._graph.add_edge(a.symbol, b.symbol, **{RELATION: fused})
        return fused

    def _check_space(self, estimate: PoseEstimate) -> None:
        """Refuse a pose of another space than the net's, before changing anything."""
        spaces = {e.space for e in self._grounded.values()}
        if self._graph.number_of_edges():
            spaces.add(self.table.space)
        if spaces and estimate.space not in spaces:
            raise RelationError(
                f"{estimate.symbol!r} is a {estimate.space.value} pose but the net "
                f"holds {spaces.pop().value} poses"
            )

    def _drop_relations(self, symbol: str) -> tuple[tuple[str, str], ...]:
        if symbol not in self._graph:
            return ()
        dropped = tuple((symbol, other) for other in self._graph.adj[symbol])
        self._graph.remove_edges_from(dropped)
        self._table = None
        return dropped

    def _refresh(self) -> None:
        """Re-derive every anchor reachable from the directly grounded ones.

        On a contradiction nothing derived is kept (never a wrong pose) and the error
        propagates to the caller.
        """
        self._derived = None
        if self._grounded:
            self._derived = reanchor(
                self.table, self._grounded, self.config.gate_probability
            )
