"""The Ray path: a local Ray instance gives the rows local workers give."""

import pytest

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import run_tasks, tasks_of
from executor.scenarios import scenario

pytest.importorskip("ray")


def test_ray_and_local_workers_give_the_same_rows() -> None:
    specs = [scenario("suitcase"), scenario("coffee")]
    tasks = tasks_of(specs, [Condition(miss=0.1)], [0, 1])
    seen: list[int] = []
    on_ray = run_tasks(
        tasks, workers=2, ray="local", advance=lambda: seen.append(1)
    ).rows
    assert len(seen) == len(tasks) == 4
    local = run_tasks(tasks, workers=1).rows
    assert on_ray == local
    assert [(r["scenario"], r["seed"]) for r in on_ray] == [
        ("suitcase", 0),
        ("suitcase", 1),
        ("coffee", 0),
        ("coffee", 1),
    ]
    assert all(r["outcome"] != "error" for r in on_ray), on_ray
