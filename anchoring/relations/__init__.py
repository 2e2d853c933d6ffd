"""Relative anchors: relations between anchors, the relation net and re-anchoring.

Modules:

* :mod:`~anchoring.relations.relation`: the relation signature of a relative anchor
  (:class:`Relation`), the net's configuration (:class:`NetConfig`), making and fusing
  relations.
* :mod:`~anchoring.relations.net`: :class:`RelationNet`, the networkx graph of relations
  and its invalidation rules.
* :mod:`~anchoring.relations.reanchor`: re-anchoring over paths (multi-hop composition,
  the fusion of parallel paths, the contradiction gate).
* :mod:`~anchoring.relations.tree`: tree-path estimates (prefix sums over a spanning tree).
* :mod:`~anchoring.relations.fusion`: path estimates of unknown correlation fused by
  covariance intersection.
* :mod:`~anchoring.relations.errors`: :class:`RelationError`, :class:`ContradictionError`.
* :mod:`~anchoring.relations.select`: choosing a detection technique, relative fallback.
* :mod:`~anchoring.relations.bench`: the re-anchoring benchmark (``anchorplan bench
  relations``).
"""

from anchoring.relations.net import RelationNet
from anchoring.relations.relation import (
    ContradictionError,
    NetConfig,
    Relation,
    RelationError,
    fuse_relation,
    relation_from,
)

__all__ = [
    "ContradictionError",
    "NetConfig",
    "Relation",
    "RelationError",
    "RelationNet",
    "fuse_relation",
    "relation_from",
]
