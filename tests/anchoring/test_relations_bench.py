"""The re-anchoring benchmark: its net and its figures."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from anchoring.relations.bench import benchmark_reanchor, build_net


def test_benchmark_net_is_connected_and_multi_hop() -> None:
    net, truth = build_net(60, np.random.default_rng(1))
    assert truth.shape == (60, 3)
    assert nx.is_connected(net.graph)
    assert net.graph.number_of_edges() > 60  # cycles, not a tree
    assert all(net.estimate(s) is None for s in net.symbols)  # nothing grounded


def test_benchmark_reports_every_size() -> None:
    result = benchmark_reanchor(sizes=(10, 40), repeats=2, seed=3)
    assert [r["n"] for r in result["results"]] == [10, 40]
    for row in result["results"]:
        assert row["reanchor_ms"] > 0 and row["min_ms"] <= row["reanchor_ms"]
        assert row["max_hops"] >= 1


def test_build_net_refuses_a_single_object() -> None:
    with pytest.raises(ValueError, match="at least 2"):
        build_net(1, np.random.default_rng(0))
