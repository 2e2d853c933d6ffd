"""Each scenario's truth scorer on a real run, and how a run's outcome is classified."""

import math
from dataclasses import replace

import pytest

from executor.core.outcome import GONE
from executor.errors import SetupError
from executor.experiments.robustness import sweep
from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.summary import summarise
from executor.experiments.robustness.sweep import Task, run_task
from executor.experiments.robustness.truth import Verdict, truth_scorer
from executor.runner import RunReport
from executor.scenarios import SCENARIOS, scenario
from executor.trace import Trace

#: What the truth scorer of a shipped scenario says of seed 0 at default settings
#: (the seeds' claims hold).
DETAIL = {
    "suitcase": "robot before",
    "coffee": "coffee in",
    "library": "1/1 books catalogued on the second shelf",
    "traffic": "anchor last grounded on car1",
}


@pytest.mark.parametrize("name", [n for n, s in SCENARIOS.items() if s.truth])
def test_every_scenario_is_scored_on_its_worlds_truth(name: str) -> None:
    settings = (("books", 1),) if "books" in SCENARIOS[name].options else ()
    row = run_task(Task(scenario(name), 0, Condition(), settings))
    assert row["outcome"] == "true_success", row
    assert row["success"] is True and row["truth"] is True
    assert DETAIL.get(name, "") in row["truth_detail"]
    assert row["mv_operations"] > 0 and row["replans"] >= 0


def test_a_reported_success_the_truth_denies_is_a_false_success(monkeypatch) -> None:
    def denies(world, trace, report):
        return Verdict(False, f"{world.held_object()} held, truth says no")

    monkeypatch.setattr(sweep, "truth_scorer", lambda spec: denies)
    row = run_task(Task(scenario("coffee"), 0, Condition()))
    assert (row["success"], row["truth"], row["outcome"]) == (
        True,
        False,
        "false_success",
    )
    (entry,) = summarise([row])
    assert entry["false_success"] == 1 and entry["true_success"] == 0
    assert entry["false_success_seeds"] == [0]


def test_a_run_that_raises_is_an_error_row_counted_apart(monkeypatch) -> None:
    def broken(world, trace, report):
        raise RuntimeError("scorer bug\nsecond line")

    monkeypatch.setattr(sweep, "truth_scorer", lambda spec: broken)
    row = run_task(Task(scenario("coffee"), 3, Condition(miss=0.1)))
    assert row["outcome"] == "error" and row["success"] is None
    assert row["reason"] == "RuntimeError: scorer bug"
    (entry,) = summarise([row])
    assert entry["errors"] == 1 and entry["runs"] == 1
    assert entry["true_success"] + entry["false_success"] + entry["honest_failure"] == 0
    assert entry["mv_operations"] is None and entry["error_seeds"] == [3]


def test_honest_failures_are_grouped_by_cause() -> None:
    base = {
        "scenario": "suitcase",
        "noise_scale": 1.0,
        "miss": 0.0,
        "detection_failure": 0.2,
        "false_positives": 0.0,
        "mv_operations": 5,
        "replans": 3,
        "outcome": "honest_failure",
    }
    rows = [
        {**base, "seed": 1, "reason": "gave up after 3 replans: b unseen for 1.5 s"},
        {**base, "seed": 2, "reason": "gave up after 3 replans: b unseen for 2.0 s"},
        {**base, "seed": 3, "reason": "no percept of c"},
    ]
    (entry,) = summarise(rows)
    assert entry["honest_failure"] == 3
    assert entry["failure_causes"] == {
        "gave up after N replans: b unseen for N s": 2,
        "no percept of c": 1,
    }


def test_a_scenario_without_a_truth_scorer_cannot_be_swept() -> None:
    with pytest.raises(SetupError, match="no truth scorer"):
        truth_scorer(replace(SCENARIOS["coffee"], truth=None))


def test_no_end_pose_is_a_success_where_no_case_is_labelled() -> None:
    import worlds
    from executor.scenarios.suitcase.truth import truth

    with worlds.make_world("suitcase", seed=0, variant="seed", label="none") as world:
        assert world.labelled is None
        verdict = truth(world, Trace(), _report(success=True))
    assert verdict.holds is False and "label on no case" in verdict.detail


def _report(success: bool, reason: str = "", goal: tuple = ()) -> RunReport:
    return RunReport(
        "test", 0, "absolute", success, 0, 0, 0, {}, reason=reason, goal=goal
    )


def test_the_sweep_counts_false_claims_and_dishonest_failures(monkeypatch) -> None:
    """A scripted truth denies a sensed atom of a success and the cause of a failure."""

    def scripted(world, trace, report):
        claims = tuple(
            f"{g.atom} (sensed true): the scripted truth says no"
            for g in report.goal
            if g.status == "sensed"
        )
        return Verdict(
            report.success,
            "scripted truth",
            false_claims=claims,
            denied="" if report.success else "the scripted truth denies it",
        )

    monkeypatch.setattr(sweep, "truth_scorer", lambda spec: scripted)
    ok = run_task(Task(scenario("suitcase"), 0, Condition()))
    failed = run_task(Task(scenario("coffee"), 1, Condition(detection_failure=0.99)))
    assert ok["outcome"] == "true_success" and ok["false_claims"]
    assert failed["outcome"] == "dishonest_failure"
    assert failed["denied"] == "the scripted truth denies it"
    (one,), (two,) = summarise([ok]), summarise([failed])
    assert one["false_claims"] == len(ok["false_claims"]) and one[
        "false_claim_seeds"
    ] == [0]
    assert two["dishonest_failures"] == 1 and two["honest_failure"] == 0
    assert two["dishonest_failure_seeds"] == [1]


def test_a_sensed_label_on_a_case_a_person_swapped_is_a_false_claim() -> None:
    import worlds
    from executor.runner import run_in_world
    from executor.scenarios.suitcase.truth import truth

    with worlds.make_world("suitcase", seed=0, label="c") as world:
        trace = Trace()
        report = run_in_world(scenario("suitcase"), world, 0, trace=trace)
        assert report.success
        sensed = [g.atom for g in report.goal if g.status == "sensed"]
        # near c: the range measured from the final images supports it
        assert sensed == ["near c", "white-label c"]
        assert truth(world, trace, report).false_claims == ()
        world.apply(worlds.UserSwapObjects("b", "c"))  # after the run: scripted
        verdict = truth(world, trace, report)
    assert verdict.holds is False
    # the robot still stands before the case c's anchor ended on (b, now)
    assert verdict.false_claims == ("white-label c (sensed true): c is b, label on c",)


@pytest.mark.parametrize(
    ("name", "reason", "denied"),
    [
        (
            "suitcase",
            "the goal atom white-label c (inferred) is false: white-label c observed "
            "False: no literal of (oneof (white-label c) (white-label b)) holds, so "
            "the world contradicts the problem",
            "the world contradicts the problem: it does not",
        ),
        (
            "suitcase",
            "observe b failed: the camera could not measure white-label b",
            "",
        ),
        (
            "coffee",
            "the-coffee-cup: the-coffee-cup-k1-0 and the-coffee-cup-k1-1 were both "
            "sensed coffee, but a definite description denotes one: the world "
            "contradicts the oneof",
            "the world contradicts the problem: it does not",
        ),
        ("coffee", "grasp the-coffee-cup failed: the gripper closed on nothing", ""),
    ],
)
def test_a_cause_the_truth_denies_is_named(name: str, reason: str, denied: str) -> None:
    spec = SCENARIOS[name]
    with spec.make_world(seed=0) as world:
        verdict = truth_scorer(spec)(world, Trace(), _report(False, reason))
    assert verdict.denied.startswith(denied)
    assert bool(verdict.denied) == bool(denied)


def test_a_cause_naming_the_taken_away_coffee_is_not_denied() -> None:
    import worlds

    reason = "the-coffee-cup: both were sensed coffee: the world contradicts the oneof"
    with worlds.make_world("coffee", seed=0) as world:
        world.apply(worlds.UserRemoveObject(world.coffee_in))
        verdict = truth_scorer(SCENARIOS["coffee"])(
            world, Trace(), _report(False, reason)
        )
    assert verdict.denied == ""


class _Cars:
    """A scripted traffic world: car1 truly at ``xy``, its percepts car1's own."""

    def __init__(self, xy: tuple[float, float]) -> None:
        import numpy as np

        from worlds.traffic.scenario import ROAD_GRAPH

        self.xy, self.graph, self.time, self.np = xy, ROAD_GRAPH, 10.0, np

    def road_graph(self):
        return self.graph

    def car_state(self, name, t):
        return self.np.array([*self.xy, 0.74]), 0.0

    def percept_source(self, pid):
        return "car1"


@pytest.mark.parametrize(
    ("xy", "holds", "where"),
    [
        ((38.0, 0.5), True, "2.0 m short of east"),
        ((49.3, 0.0), True, "past east by 9.3 m"),
        ((35.0, 0.0), False, "5.0 m short of east"),
        ((40.0, 8.0), False, "off the road into east"),
    ],
)
def test_a_car_followed_past_the_end_node_reached_it(xy, holds, where) -> None:
    # The car drives on: the robot that saw it last beyond the end node
    # followed it there; one that stopped short of it did not.
    from executor.scenarios.traffic.truth import truth

    trace = Trace()
    trace.emit("anchoring", 9.9, operation="tracked", symbol="car1", percept="camera:3")
    report = RunReport(
        "traffic", 0, "absolute", True, 0, 0, 0, {}, extra={"wrong_frames": 0}
    )
    verdict = truth(_Cars(xy), trace, report)
    assert verdict.holds is holds and where in verdict.detail, verdict


GONE_C = (
    "c: nothing in view matches a {black, small} (expected near (3.25, -0.08), "
    "sigma 0.20 m) (best degree 0.00); not seen where it is expected (gone, or out "
    "of sight) (gave up after 3 replans)"
)


CUPS_AWAY = (
    "the-coffee-cup: nothing in view matches the {coffee, white} (best degree "
    "0.00); {n} of the 2 objects of class cup the world model has: 12 images in a "
    f"row showed where they are expected and nothing of the class {GONE}"
)


@pytest.mark.parametrize(
    ("removed", "n", "denied"),
    [
        ((), 1, "1 of the cups gone, or out of sight: cup1, cup2 there, in view"),
        (("cup1",), 1, ""),
        (("cup1",), 2, "2 of the cups gone, or out of sight: cup2 there, in view"),
        (("cup1", "cup2"), 2, ""),
    ],
)
def test_cups_said_gone_are_denied_while_the_camera_sees_them(
    removed: tuple[str, ...], n: int, denied: str
) -> None:
    import worlds

    with worlds.make_world("coffee", seed=0) as world:
        for cup in removed:
            world.apply(worlds.UserRemoveObject(cup))
        reason = CUPS_AWAY.replace("{n}", str(n))
        verdict = truth_scorer(SCENARIOS["coffee"])(
            world, Trace(), _report(False, reason)
        )
    assert verdict.denied == denied


CUPS_NOT_DETECTED = (
    "the-coffee-cup: none of the 1 candidate(s) found was sensed coffee (by "
    "smell); {n} of the 2 objects of class cup the world model has were not "
    "found where they were expected, nor in any of the run's cup images {i} to "
    "{j}: not detected (gone, moved out of view, or missed by the detector)"
)


@pytest.mark.parametrize(
    ("removed", "n", "images", "denied"),
    [
        # Image 1 shows both cups from the start pose, image 2 (facing away) none.
        ((), 1, (1, 2), "1 of the cups not detected in cup images 1 to 2: cup1, cup2"),
        ((), 1, (2, 2), ""),
        ((), 2, (2, 2), ""),
        (("cup1",), 1, (1, 2), ""),
        (("cup1",), 2, (1, 2), "2 of the cups not detected in cup images 1 to 2: cup2"),
    ],
)
def test_cups_said_not_detected_are_denied_when_the_detector_gave_them(
    removed: tuple[str, ...], n: int, images: tuple[int, int], denied: str
) -> None:
    import worlds

    with worlds.make_world("coffee", seed=0) as world:
        for cup in removed:
            world.apply(worlds.UserRemoveObject(cup))
        world.sense(worlds.CameraRequest("cup"))
        world.apply(worlds.MoveTo(worlds.Pose2D(0.0, 0.0, math.pi)))
        world.sense(worlds.CameraRequest("cup"))
        assert len(world.head_detected) == 2 and not world.head_detected[1]
        reason = (
            CUPS_NOT_DETECTED.replace("{n}", str(n))
            .replace("{i}", str(images[0]))
            .replace("{j}", str(images[1]))
        )
        verdict = truth_scorer(SCENARIOS["coffee"])(
            world, Trace(), _report(False, reason)
        )
    assert verdict.denied.startswith(denied) and bool(verdict.denied) == bool(denied)


@pytest.mark.parametrize(
    ("removed", "denied"),
    [(True, ""), (False, "c gone, or out of sight: it is there, in view")],
)
def test_a_case_said_gone_is_denied_while_it_is_there_in_view(
    removed: bool, denied: str
) -> None:
    import worlds

    with worlds.make_world("suitcase", seed=0) as world:
        if removed:
            world.apply(worlds.UserRemoveObject("c"))
        assert world.in_view("c") is not removed  # the start pose sees every case
        verdict = truth_scorer(SCENARIOS["suitcase"])(
            world, Trace(), _report(False, GONE_C)
        )
    assert verdict.denied == denied


def test_a_task_gives_its_run_options_to_the_run(monkeypatch) -> None:
    import executor.runner

    given: list[object] = []
    real = executor.runner.run_in_world

    def recording(*args, **kwargs):
        given.append(kwargs.get("options"))
        return real(*args, **kwargs)

    monkeypatch.setattr(executor.runner, "run_in_world", recording)
    settings = (("no_constraint", True),)
    row = run_task(Task(scenario("traffic"), 0, Condition(), settings))
    assert given == [{"no_constraint": True}]
    assert row["options"] == {"no_constraint": True}
