"""End to end: follow car1 under the bridge in the pybullet traffic world.

The images are shrunk to 160×120 to keep the tests quick (the default run uses
320×240); the cars still cover some 50 pixels each from 40 m up.
"""

import json

import pytest

from executor.cli import main
from executor.commands.run import account
from executor.errors import SetupError
from executor.runner import PlanCache, run_in_world
from executor.scenario import load
from executor.scenarios import scenario
from executor.trace import Trace
from worlds.camera import CameraConfig
from worlds.traffic import TrafficWorld

SMALL = CameraConfig(
    width=160, height=120, near=1.0, far=100.0, min_pixels=10, monocular=True
)


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


@pytest.fixture(scope="module")
def runs(plans):
    """Each (seed, constraint) run once per module: (report, trace)."""
    done = {}

    def get(seed, constraint=True):
        if (seed, constraint) not in done:
            trace = Trace()
            done[seed, constraint] = (run(seed, plans, constraint, trace), trace)
        return done[seed, constraint]

    return get


def run(seed, plans, constraint=True, trace=None):
    with TrafficWorld(seed=seed, camera=SMALL) as world:
        return run_in_world(
            scenario("traffic"),
            world,
            seed,
            plans=plans,
            options=None if constraint else {"no_constraint": True},
            trace=trace,
        )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_with_the_road_constraint_car1_is_followed_without_a_wrong_frame(seed, runs):
    report, trace = runs(seed)
    assert report.success, report.reason
    extra = report.extra
    assert extra["referential_correctness"] == 1.0
    assert extra["wrong_switches"] == extra["wrong_frames"] == 0
    assert extra["vetoed"] >= 1  # car2 on the deck was offered and refused
    assert extra["reacquired"] >= 1 and report.anchoring["reacquire"] >= 1
    assert extra["predicted_frames"] >= 5  # under the bridge: prediction only
    follow = trace.of_kind("follow")
    predicted = [r for r in follow if r["status"] == "predicted"]
    # Seed 001, Sec. 4.2: Track is offered car2 where car1 would be and vetoes
    # it; the anchor goes on by prediction, then Reacquire takes over.
    assert any(r["modality"] == "track" and r["vetoes"] for r in predicted)
    assert any(r["modality"] == "reacquire" for r in predicted)
    # Reacquired after the bridge, east of it (the far end), on the lower road.
    reacquired = next(r for r in follow if r["status"] == "grounded")
    assert reacquired["start"] > predicted[0]["start"]
    vetoes = [r for r in trace.of_kind("anchoring") if r["operation"] == "vetoed"]
    # The road topology's veto; the footprint's may come first (a compact region
    # showing its whole outline, which the pixel detector measures near the deck).
    assert any("car1 is on the lower road" in v["detail"] for v in vetoes)
    text = account(report, trace, load(scenario("traffic").summary))
    assert "predicted only by reacquire" in text and "vetoed" in text
    assert "referential correctness 100.0%" in text


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_without_the_constraint_the_anchor_switches_to_car2(seed, runs):
    report, _ = runs(seed, constraint=False)
    extra = report.extra
    assert extra["vetoed"] == 0 and extra["constraint"] is False
    # Measured over 20 seeds (executor.scenarios.traffic.seeds): Track takes car2 on
    # the bridge in every seed, so the scored seeds must show it.
    assert extra["wrong_switches"] >= 1
    assert extra["referential_correctness"] < 1.0
    if not report.success:
        assert "left the road" in report.reason


def test_the_run_json_has_the_standard_and_the_traffic_keys(runs):
    data = runs(0)[0].to_json()
    standard = {"scenario", "seed", "mode", "success", "steps", "mv_operations"}
    assert standard | {"replans", "anchoring"} <= set(data)
    assert {"referential_correctness", "wrong_switches", "vetoed"} <= set(data)
    assert data["steps"] == 2  # follow west -> under-bridge, under-bridge -> east
    assert data["mv_operations"] >= data["frames"]
    json.dumps(data)


def test_traffic_runs_in_absolute_mode_only(plans):
    with TrafficWorld(seed=0, camera=SMALL) as world:
        with pytest.raises(SetupError, match="absolute mode only"):
            run_in_world(scenario("traffic"), world, 0, "relative", plans=plans)


def test_no_constraint_is_refused_for_a_scenario_without_one(capsys):
    assert main(["run", "suitcase", "--no-constraint"]) == 2
    assert "takes no --no-constraint" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("constraint", [True, False])
def test_twenty_seeds(constraint, plans):
    reports = [run(seed, plans, constraint=constraint) for seed in range(20)]
    correct = [r.extra["referential_correctness"] for r in reports]
    if constraint:
        assert all(r.success for r in reports) and min(correct) == 1.0
    else:
        assert all(r.extra["wrong_switches"] >= 1 for r in reports)


def test_false_positives_are_not_taken_for_car1():
    # The oracle detector, false positives 1, seed 32: after the bridge a
    # spurious percept lies where Reacquire looks, and another where Track
    # looks. A reacquisition is confirmed in 2 of 3 frames, and a spurious
    # percept is not there again where it predicts its car, so neither grounds
    # the anchor.
    from executor.experiments.robustness.conditions import Condition
    from executor.experiments.robustness.sweep import Task, run_task, settings_of

    spec = scenario("traffic")
    oracle = settings_of(spec, {}, "oracle")
    row = run_task(Task(spec, 32, Condition(false_positives=1.0), oracle))
    assert row["outcome"] == "true_success", row["truth_detail"]
    assert "0 frame(s) on another percept" in row["truth_detail"]


def test_a_car_that_left_the_road_unseen_is_lost_not_followed() -> None:
    """A prediction that reaches the east end alone does not say car1 arrived (seed
    3000, the oracle detector)."""
    from executor.experiments.robustness.conditions import Condition
    from executor.experiments.robustness.sweep import Task, run_task, settings_of

    spec = scenario("traffic")
    oracle = settings_of(spec, {}, "oracle")
    row = run_task(
        Task(spec, 3000, Condition(disturb="remove", disturb_rate=3.0), oracle)
    )
    assert "car1 left the road" in row["disturbances"]
    assert row["outcome"] == "honest_failure", row
    assert "lost car1: unseen for" in row["reason"]


def test_a_car_taken_away_under_the_bridge_is_said_gone() -> None:
    """Seed 9404, the oracle detector, one removal: car1 is taken away under the
    bridge. Reacquire predicts it on for 19.7 s, no car is seen on its road, and
    the prediction leaves the road to the side, short of the east end: the
    failure says car1 is gone, or out of sight, and the truth does not deny it."""
    from executor.core.outcome import GONE
    from executor.experiments.robustness.conditions import Condition
    from executor.experiments.robustness.sweep import Task, run_task, settings_of

    spec = scenario("traffic")
    row = run_task(
        Task(spec, 9404, Condition(disturb="remove"), settings_of(spec, {}, "oracle"))
    )
    assert row["disturbances"] == ["car1 left the road"]
    assert row["outcome"] == "honest_failure", row
    assert "prediction left the road from under-bridge to east (" in row["reason"]
    assert GONE in row["reason"] and not row["denied"]


def test_a_spurious_car_lying_across_the_road_is_not_tracked_as_car1() -> None:
    """Every camera fault at once, seed 9109, the oracle detector: where car1 goes under
    the deck, a spurious region lies on its road, 1.8 m to the side, its long axis
    across the road. The road-topology constraint refuses it, so car1 is predicted
    through the bridge and reacquired at the far end, every frame on car1."""
    from executor.experiments.robustness.conditions import Condition
    from executor.experiments.robustness.sweep import Task, run_task, settings_of

    knobs = Condition(
        noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    spec = scenario("traffic")
    row = run_task(Task(spec, 9109, knobs, settings_of(spec, {}, "oracle")))
    assert row["outcome"] == "true_success", row["truth_detail"]
    assert "0 frame(s) on another percept" in row["truth_detail"]


ALL_KNOBS = {
    "noise_scale": 3.0,
    "miss": 0.3,
    "detection_failure": 0.2,
    "false_positives": 1.0,
}


def test_a_follow_lost_on_a_spurious_region_says_where_car1_was_seen() -> None:
    """Every camera fault at once, seed 9340, the oracle detector: car1 is found, then
    unseen for 0.6 s, and Track takes a spurious region 16 m ahead and 4.3 m off its
    road (farther than the map's tolerance, where the road map vetoes nothing). The
    anchor's prediction leaves the road; the failure names the car percepts seen on
    car1's road and not taken, and does not claim car1 gone while it is in view."""
    from executor.core.outcome import GONE
    from executor.experiments.robustness.conditions import Condition
    from executor.experiments.robustness.sweep import Task, run_task, settings_of

    spec = scenario("traffic")
    oracle = settings_of(spec, {}, "oracle")
    row = run_task(Task(spec, 9340, Condition(**ALL_KNOBS), oracle))
    assert row["outcome"] == "honest_failure", (row["truth_detail"], row["reason"])
    assert GONE not in row["reason"]
    assert "seen on its road since, not taken for car1" in row["reason"]


def test_a_follow_that_lost_car1_says_where_a_car_was_seen_not_gone() -> None:
    """Seed 9340, the oracle detector, every camera fault, without the road constraint:
    Track takes the spurious region and the anchor runs off past the east end while car1
    is seen on its road. The failure names that sighting; it does not claim car1 gone,
    which the truth would deny."""
    from executor.core.outcome import GONE
    from executor.experiments.robustness.truth import classify, truth_scorer
    from executor.runner import world_params

    spec = scenario("traffic")
    options = {**ALL_KNOBS, "no_constraint": True, "detector": "oracle"}
    trace = Trace()
    with spec.make_world(seed=9340, **world_params(spec, options)) as world:
        report = run_in_world(spec, world, 9340, trace=trace, options=options)
        verdict = truth_scorer(spec)(world, trace, report)
    assert classify(report.success, verdict) == "honest_failure", report.reason
    assert GONE not in report.reason and not verdict.denied
    assert "seen on its road since, not taken for car1: the latest at" in (
        report.reason
    )


@pytest.mark.parametrize("seed", [9668, 9688])
def test_a_compact_spurious_region_is_not_taken_for_car1_by_the_pixel_detector(
    seed,
) -> None:
    """Every camera fault at once, the pixel detector, seeds 9668 and 9688: spurious
    patches of car colour, whole in the image and compact, lie where car1's anchor
    looks for it (9668: beside car1 in a frame that missed car1, 2.9 m behind it;
    9688: two off the road beyond the bridge, which would confirm a reacquisition
    between them). A car seen whole is elongated, so the anchor is refused them,
    and car1 is followed to the east end with every frame on car1."""
    from executor.experiments.robustness.conditions import Condition
    from executor.experiments.robustness.sweep import Task, run_task, settings_of

    spec = scenario("traffic")
    pixels = settings_of(spec, {}, "pixels")
    row = run_task(Task(spec, seed, Condition(**ALL_KNOBS), pixels))
    assert row["outcome"] == "true_success", row["truth_detail"]
    assert "0 frame(s) on another percept" in row["truth_detail"]
