"""Benchmark: re-anchoring a net of N objects from one detection after a robot move.

The net is a library-like room: N objects scattered uniformly (one per square metre),
seen from N robot poses, each view relating the object it faces to its four nearest
neighbours (so paths are multi-hop and the net has cycles). After a robot move one
object is detected again and every other object is re-anchored through the net; the
time of :meth:`RelationNet.ground` (gate, re-anchoring, fusion) is what is measured.

``anchorplan bench relations`` runs it (:mod:`executor.commands.bench_relations`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import networkx as nx
import numpy as np
from scipy.spatial import cKDTree

from anchoring.poses import PoseEstimate, se2_relative
from anchoring.relations.net import RelationNet
from anchoring.relations.relation import NetConfig, relation_from

#: Detection covariance of the simulated stereo camera (m², m², rad²).
DETECTION_COV = np.diag([0.000225, 0.0004, 5 * np.radians(1.0) ** 2])
NEIGHBOURS = 4


def build_net(n: int, rng: np.random.Generator) -> tuple[RelationNet, np.ndarray]:
    """Build a connected relation net of ``n`` objects from simulated views.

    Args:
        n: Number of objects (at least 2).
        rng: The random generator.

    Returns:
        ``(net, truth)``: the net in epoch 1 with no anchor grounded, and the true
        object poses ``(n, 3)``.

    Raises:
        ValueError: If ``n < 2``.
    """
    if n < 2:
        raise ValueError(f"a net needs at least 2 objects, got {n}")
    side = np.sqrt(n)
    truth = np.column_stack(
        [
            rng.uniform(0, side, n),
            rng.uniform(0, side, n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )
    tree = cKDTree(truth[:, :2])
    k = min(NEIGHBOURS + 1, n)
    _, near = tree.query(truth[:, :2], k=k)
    pairs = {
        tuple(sorted((int(i), int(j)))) for i, row in enumerate(near) for j in row[1:]
    }
    # Bridge components (a view that happened to see both) so one detection reaches all.
    g = nx.Graph(list(pairs))
    g.add_nodes_from(range(n))
    comps = [sorted(c) for c in nx.connected_components(g)]
    for comp in comps[1:]:
        main = np.array(comps[0])
        dist, idx = cKDTree(truth[main, :2]).query(truth[comp, :2])
        best = int(np.argmin(dist))
        pairs.add(tuple(sorted((int(comp[best]), int(main[idx[best]])))))
    config = NetConfig(accuracy_mode="axes")
    net = RelationNet(config)
    for i, j in sorted(pairs):
        robot = np.array([*truth[i, :2] - 1.0, rng.uniform(-np.pi, np.pi)])
        seen = []
        for obj in (i, j):
            rel, _, _ = se2_relative(robot, truth[obj])  # the object in the robot frame
            noisy = rng.multivariate_normal(rel, DETECTION_COV)
            seen.append(PoseEstimate(f"o{obj}", noisy, DETECTION_COV, net.epoch))
        net.add_relation(relation_from(seen[0], seen[1], config))
        net.robot_moved()  # every view is its own robot pose
    return net, truth


def time_reanchor(
    net: RelationNet, truth: np.ndarray, rng: np.random.Generator
) -> float:
    """Move the robot, detect one object and return the grounding time in ms."""
    net.robot_moved()
    obj = int(rng.integers(len(truth)))
    robot = np.array([*truth[obj, :2] - 1.0, 0.3])
    rel, _, _ = se2_relative(robot, truth[obj])
    seen = PoseEstimate(f"o{obj}", rel, DETECTION_COV, net.epoch)
    start = time.perf_counter()
    report = net.ground(seen)
    elapsed = time.perf_counter() - start
    if len(report.derived) != len(truth) - 1:
        raise RuntimeError(f"re-anchored {len(report.derived)} of {len(truth) - 1}")
    return 1e3 * elapsed


def benchmark_reanchor(
    sizes: Sequence[int] = (10, 100, 1000), repeats: int = 20, seed: int = 0
) -> dict:
    """Time re-anchoring after a robot move for nets of the given sizes.

    Args:
        sizes: Net sizes ``N``.
        repeats: Timed repetitions per size (the median is reported).
        seed: Seed of the random generator.

    Returns:
        ``{"results": [{"n", "reanchor_ms", "min_ms", "max_hops", "edges"}, ...]}``.
    """
    results = []
    for n in sizes:
        rng = np.random.default_rng([seed, n])  # each net independent of the others
        net, truth = build_net(n, rng)
        times = [time_reanchor(net, truth, rng) for _ in range(repeats)]
        derived = net.reanchoring
        if derived is None:  # pragma: no cover - time_reanchor checked it
            raise RuntimeError("nothing was re-anchored")
        results.append(
            {
                "n": n,
                "reanchor_ms": float(np.median(times)),
                "min_ms": float(np.min(times)),
                "max_hops": int(derived.hops.max()),
                "edges": net.graph.number_of_edges(),
            }
        )
    return {"results": results, "repeats": repeats, "seed": seed}


def format_results(result: dict) -> str:
    """Format the benchmark figures as a table."""
    lines = [f"{'n':>6} {'reanchor_ms':>12} {'min_ms':>8} {'edges':>6} {'max_hops':>9}"]
    for row in result["results"]:
        lines.append(
            f"{row['n']:>6} {row['reanchor_ms']:>12.2f} {row['min_ms']:>8.2f} "
            f"{row['edges']:>6} {row['max_hops']:>9}"
        )
    return "\n".join(lines)
