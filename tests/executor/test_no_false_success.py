"""End to end: the issue's false successes are now true successes or honest failures.

Each run is scored against the world's evaluator-only truth (``held_object``,
``coffee_in``), read here in the test only, never by the executor.
"""

import pytest

import worlds
from executor.runner import run_in_world
from executor.trace import Trace


def coffee_run(seed: int, **knobs):
    faults = worlds.SensorFaults(**knobs)
    trace = Trace()
    with worlds.make_world("coffee", seed=seed, faults=faults) as world:
        report = run_in_world("coffee", world, seed, "absolute", trace=trace)
        return report, world.held_object(), world.coffee_in, trace


@pytest.mark.parametrize(
    "seed, knobs", [(4, {"miss": 0.3}), (7, {"miss": 0.3}), (3, {"noise_scale": 2.0})]
)
def test_the_unsmelled_cup_is_smelled_before_it_is_grasped(seed, knobs):
    report, held, coffee_in, trace = coffee_run(seed, **knobs)
    assert not (report.success and held != coffee_in), "a false success"
    assert report.success, report.reason
    assert held == coffee_in
    hypotheses = [r for r in trace.records if r["kind"] == "hypothesis"]
    smells = [
        r
        for r in trace.records
        if r["kind"] == "step" and r["action"].startswith("smell")
    ]
    assert hypotheses and smells


def test_a_first_image_without_any_cup_is_looked_at_again():
    # seed 2, miss 0.3: both cups are missed in the first image; Find looks again
    # instead of failing on the same image three replans in a row.
    report, held, coffee_in, trace = coffee_run(2, miss=0.3)
    assert report.success, report.reason
    assert held == coffee_in
    assert report.replans == 0
