"""End to end: a spurious percept does not make a description ambiguous.

Library, false positives 1 per image: a spurious cart (or holder) percept beside
the real one makes Find ambiguous, and nothing can sense them apart. Each
candidate is looked at again at its place; the spurious one is not there, and the
run goes on. Scored against the world's evaluator-only truth.
"""

import pytest

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.truth import truth_scorer
from executor.runner import run_in_world, world_params
from executor.scenarios import scenario
from executor.trace import Trace


def library_run(seed: int, condition: Condition):
    spec = scenario("library")
    params = world_params(spec, {**condition.options(), "books": 1})
    trace = Trace()
    with spec.make_world(seed=seed, **params) as world:
        report = run_in_world(scenario("library"), world, seed, "absolute", trace=trace)
        verdict = truth_scorer(spec)(world, trace, report)
    return report, verdict, trace


def test_a_spurious_candidate_not_seen_again_is_ruled_out():
    report, verdict, trace = library_run(1, Condition(false_positives=1.0))
    assert report.success, report.reason
    assert verdict.holds, verdict.detail
    transient = [r for r in trace.of_kind("hypothesis") if "transient" in r]
    assert transient, "no candidate was ruled out"
    looks = report.verification["looks"]
    assert looks >= 3  # a candidate not seen again had all its fresh images
    assert report.verification["acquisitions"] >= looks  # counted apart


@pytest.mark.parametrize("seed", [0, 1])
def test_without_false_positives_nothing_is_looked_at_again(seed):
    report, verdict, trace = library_run(seed, Condition())
    assert report.success and verdict.holds
    assert report.verification["looks"] == 0
    assert not [r for r in trace.of_kind("hypothesis") if "transient" in r]
