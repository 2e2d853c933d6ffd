"""Benchmark of one anchoring cycle: fuzzy matching, gating, assignment, Kalman update.

A synthetic scene of N moving objects with 6 attributes each (3D position with
covariance, hsv colour, size, shape class, visible fraction, odour vector) is observed
with noise; N anchors that were tracking those objects run one cycle against the N new
percepts. Two figures per N, both medians over repeats:

* ``cycle_ms``: :func:`anchoring.cycle.run_cycle` on stacked states and a percept
  table, i.e. the vectorised cycle itself;
* ``full_ms``: :meth:`anchoring.manager.Anchoring.track_all` from ``Percept`` objects to
  new ``Anchor`` values and events, i.e. the cycle plus building the table and the
  per-anchor Python objects.

Each figure is also given as CPU time (``*_cpu_ms``), which other processes on a
shared machine inflate less, and the cycle also as its least wall time
(``cycle_min_ms``), the run least disturbed by them.

The scene generator knows which percept came from which object and reports the
fraction of anchors assigned to their own object (``correct``): a check that the fast
path is also right. The anchoring code never sees that truth.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from anchoring.anchor import Anchor, AnchorStatus, SpatialState
from anchoring.cycle import CycleParams, run_cycle
from anchoring.description import SymbolicDescription, the
from anchoring.manager import Anchoring, AnchoringSnapshot
from anchoring.matching import index_descriptions
from anchoring.percept import Percept
from anchoring.predicates import (
    Categorical,
    Gaussian,
    Grounding,
    PredicateGrounding,
    Trapezoid,
)
from anchoring.table import PerceptTable
from anchoring.track import TrackParams, stack_states

SHAPES = ("cup", "box", "bottle", "book")
HUES = {"red": 0.0, "green": 1 / 3, "blue": 2 / 3}
ODOURS = {"coffee": (1.0, 0.0, 0.0, 0.0), "tea": (0.0, 1.0, 0.0, 0.0)}
DEFAULT_SIZES = (10, 100, 1000)


def bench_grounding() -> Grounding:
    """Return the grounding of the benchmark's predicates."""
    g = Grounding()
    for shape in SHAPES:
        g.register(shape, PredicateGrounding("shape", Categorical({shape: 1.0})))
    for name, hue in HUES.items():
        fuzzy = Trapezoid(hue - 0.1, hue - 0.05, hue + 0.05, hue + 0.1, period=1.0)
        g.register(name, PredicateGrounding("hsv", fuzzy, component=0))
    g.register("small", PredicateGrounding("size", Trapezoid(0.0, 0.0, 0.15, 0.25), 0))
    g.register("large", PredicateGrounding("size", Trapezoid(0.15, 0.25, 2.0, 3.0), 0))
    g.register("visible", PredicateGrounding("visible", Trapezoid(0.2, 0.5, 1.0, 1.0)))
    for name, proto in ODOURS.items():
        g.register(name, PredicateGrounding("odour", Gaussian(proto, 0.4)))
    return g


@dataclass(frozen=True, slots=True, eq=False)
class Scene:
    """N anchors tracking N objects, and the N percepts of the next cycle."""

    anchors: tuple[Anchor, ...]
    percepts: tuple[Percept, ...]
    truth: np.ndarray  # truth[i] = row of the percept of anchor i's object
    dt: float


def make_scene(n: int, rng: np.random.Generator, dt: float = 0.1) -> Scene:
    """Build a scene of ``n`` objects on a table-top grid with noisy percepts."""
    if n < 1:
        raise ValueError(f"need at least one object, got {n}")
    spacing = 0.3  # objects about 30 cm apart, so gates rarely overlap but sometimes do
    side = int(np.ceil(np.sqrt(n)))
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[
        :n
    ]
    position = np.column_stack([grid * spacing, np.zeros(n)])
    position += rng.normal(0.0, 0.05, position.shape)
    velocity = rng.normal(0.0, 0.1, (n, 3)) * np.array([1.0, 1.0, 0.0])
    shape = rng.choice(SHAPES, n)
    colour = rng.choice(list(HUES), n)
    small = rng.random(n) < 0.5
    odour = rng.choice(list(ODOURS), n)
    hsv = np.column_stack([[HUES[c] for c in colour], np.full(n, 0.8), np.full(n, 0.7)])
    width = np.where(small, 0.1, 0.4)
    size = np.column_stack([width, width, width])
    noise = 0.01
    cov = np.eye(3) * noise**2
    anchors = []
    for i in range(n):
        # One predicate on each of the five non-spatial attributes; the sixth,
        # the position, is matched by the gate.
        description: SymbolicDescription = the(
            str(shape[i]),
            str(colour[i]),
            "small" if small[i] else "large",
            "visible",
            str(odour[i]),
        )
        state_x = np.concatenate([position[i], velocity[i]])
        state_P = np.diag([noise**2] * 3 + [0.05**2] * 3)
        attributes = {"shape": str(shape[i]), "hsv": hsv[i], "size": size[i]}
        anchors.append(
            Anchor(
                symbol=f"obj-{i}",
                description=description,
                percept=None,
                signature=attributes,
                state=SpatialState(state_x, state_P),
                time=0.0,
                time_grounded=0.0,
                status=AnchorStatus.TRACKED,
            )
        )
    truth = rng.permutation(n)  # percept order unrelated to anchor order
    moved = position + velocity * dt + rng.normal(0.0, noise, position.shape)
    percepts: list[Percept | None] = [None] * n
    for i in range(n):
        percepts[truth[i]] = Percept(
            id=f"p{truth[i]}",
            sensor="camera",
            timestamp=dt,
            attributes={
                "position": moved[i],
                "hsv": hsv[i] + rng.normal(0.0, 0.01, 3),
                "size": size[i] + rng.normal(0.0, 0.01, 3),
                "shape": str(shape[i]),
                "visible": float(rng.uniform(0.6, 1.0)),
                "odour": np.array(ODOURS[str(odour[i])]) + rng.normal(0.0, 0.05, 4),
            },
            covariances={"position": cov},
        )
    return Scene(tuple(anchors), tuple(p for p in percepts if p is not None), truth, dt)


def _median_ms(fn, repeats: int, setup=None) -> tuple[float, float, float]:
    """Return the median wall time, median CPU time and least wall time in ms.

    ``setup`` is not timed. CPU time is reported beside wall time because on a
    shared machine the wall time also counts the time other processes hold the core.
    """
    prepare = setup or (lambda: None)
    fn(prepare())  # warm caches and lazy imports once
    wall, cpu = [], []
    for _ in range(repeats):
        argument = prepare()
        start, start_cpu = time.perf_counter(), time.process_time()
        fn(argument)
        cpu.append((time.process_time() - start_cpu) * 1e3)
        wall.append((time.perf_counter() - start) * 1e3)
    return statistics.median(wall), statistics.median(cpu), min(wall)


def bench_cycle(n: int, repeats: int, seed: int = 0) -> dict[str, float | int]:
    """Time one cycle for ``n`` anchors and ``n`` percepts.

    Returns:
        ``{"n", "cycle_ms", "cycle_cpu_ms", "cycle_min_ms", "full_ms",
        "full_cpu_ms", "correct", "repeats"}`` (medians, and the least cycle, in ms).
    """
    rng = np.random.default_rng(seed)
    scene = make_scene(n, rng)
    grounding = bench_grounding()
    params = CycleParams()
    x, P, has = stack_states(scene.anchors)
    # The anchors' descriptions persist across cycles, so they are indexed once.
    descriptions = index_descriptions([a.description for a in scene.anchors], grounding)
    table = PerceptTable.from_percepts(scene.percepts)

    def cycle(_: object = None):
        return run_cycle(x, P, has, descriptions, table, scene.dt, grounding, params)

    result = cycle()
    correct = float(np.mean(result.assigned == scene.truth))

    def fresh_manager() -> Anchoring:
        manager = Anchoring(grounding, track_params=TrackParams(cycle=params))
        manager.restore(AnchoringSnapshot({a.symbol: a for a in scene.anchors}))
        return manager

    def full(manager: Anchoring):
        return manager.track_all(scene.percepts, scene.dt)

    cycle_ms, cycle_cpu_ms, cycle_min_ms = _median_ms(cycle, repeats)
    full_ms, full_cpu_ms, _ = _median_ms(full, max(3, repeats // 10), fresh_manager)
    return {
        "n": n,
        "cycle_ms": cycle_ms,
        "cycle_cpu_ms": cycle_cpu_ms,
        "cycle_min_ms": cycle_min_ms,
        "full_ms": full_ms,
        "full_cpu_ms": full_cpu_ms,
        "correct": correct,
        "repeats": repeats,
    }


def run_benchmark(
    sizes: Sequence[int] = DEFAULT_SIZES, repeats: int | None = None, seed: int = 0
) -> dict[str, list[dict[str, float | int]]]:
    """Run :func:`bench_cycle` for every size.

    Args:
        sizes: The values of N.
        repeats: Timed repeats per size (default: more for small N).
        seed: Seed of the scene generator.

    Returns:
        ``{"results": [{"n": ..., "cycle_ms": ..., ...}, ...]}``.
    """
    results = []
    for n in sizes:
        count = repeats if repeats is not None else max(10, min(300, 30000 // n))
        results.append(bench_cycle(n, count, seed))
    return {"results": results}
