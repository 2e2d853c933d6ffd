"""End to end: runs that tempt a false success end in a true success or an honest failure.

Each run is scored against the world's evaluator-only truth (``held_object``,
``coffee_in``), read here in the test only, never by the executor. The situations
are the oracle detector's (its draws made them on these seeds and knobs), so the
worlds run it.
"""

import pytest

import worlds
from executor.runner import run_in_world
from executor.scenarios import scenario
from executor.trace import Trace


def coffee_run(seed: int, detector: str = "oracle", **knobs):
    faults = worlds.Faults(**knobs)
    trace = Trace()
    with worlds.make_world(
        "coffee", seed=seed, faults=faults, detector=detector
    ) as world:
        report = run_in_world(scenario("coffee"), world, seed, "absolute", trace=trace)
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


def test_a_cup_singled_out_by_elimination_is_smelled_before_it_is_trusted():
    # seed 4, noise x2: the nose reads the coffee cup as "not coffee" (three
    # agreeing readings: its error there is a bias, not noise), so by the oneof
    # the other cup would be "the cup of coffee", and grasped: the chocolate.
    # Smelled itself, it reads false too: no cup is sensed coffee, and the
    # cups' mean log-odds are compared (the unit's bias is common to both): the
    # coffee cup's beats the chocolate's by the margin, inferred by comparison.
    report, held, coffee_in, trace = coffee_run(4, noise_scale=2.0)
    confirmed = [r for r in trace.of_kind("hypothesis") if "confirmed" in r]
    assert [r["confirmed"] for r in confirmed] == [False]
    assert report.success, report.reason
    assert held == coffee_in
    goal = {g.atom: g.to_json() for g in report.goal}
    assert goal["coffee the-coffee-cup"]["source"] == "inferred by comparison"


def test_the_cup_smelled_is_the_cup_anchored_not_its_look_alike():
    # seed 21, noise x2 + miss 0.3: at the candidate the robot smells coffee
    # three times, but the cup it stands at is missed in that image and the
    # candidate's anchor goes onto the chocolate cup beside it. The symbol is
    # bound to a percept at the place smelled, so the chocolate is not grasped.
    report, held, coffee_in, trace = coffee_run(21, noise_scale=2.0, miss=0.3)
    assert report.success, report.reason
    assert held == coffee_in


def test_a_predicted_cup_is_not_tracked_onto_the_cup_excluded_beside_it():
    # seed 21, miss 0.3: the coffee cup, verified, is missed in the image after
    # the approach, and the only cup in view is the chocolate, where the
    # excluded candidate's anchor is: Track does not take that percept.
    report, held, coffee_in, trace = coffee_run(21, miss=0.3)
    assert report.success, report.reason
    assert held == coffee_in


def test_a_reacquired_cup_away_from_where_coffee_was_smelled_is_refused():
    # seed 30, noise x2 + miss 0.3: the only cup in the first image is smelled
    # (coffee, three readings) and the symbol bound there; after the approach
    # the coffee cup is missed and the chocolate, never smelled, is in view
    # 0.3 m away. Reacquire may not take it: the anchor is held to the place
    # sensed.
    report, held, coffee_in, trace = coffee_run(30, noise_scale=2.0, miss=0.3)
    assert report.success, report.reason
    assert held == coffee_in
    refused = [
        r
        for r in trace.of_kind("anchoring")
        if r["operation"] == "refused" and r["symbol"] == "the-coffee-cup"
    ]
    assert refused and "was sensed" in refused[0]["detail"]


def test_a_disambiguation_decides_on_three_agreeing_smells():
    report, held, coffee_in, trace = coffee_run(0)
    assert report.success and held == coffee_in
    smells = [r for r in trace.of_kind("acquisition") if r["sensor"] == "nose"]
    assert len(smells) >= 3
    steps = [r for r in trace.of_kind("step") if r["action"].startswith("smell")]
    assert len(smells) >= 3 * len(steps)


def test_a_first_image_without_any_cup_is_looked_at_again():
    # seed 2, miss 0.3: both cups are missed in the first image; Find looks
    # again in a fresh image, without a replan.
    report, held, coffee_in, trace = coffee_run(2, miss=0.3)
    assert report.success, report.reason
    assert held == coffee_in
    assert report.replans == 0


def suitcase_run(seed: int, **knobs):
    from executor.scenarios.suitcase.experiment import faced

    faults = worlds.Faults(**knobs)
    trace = Trace()
    with worlds.make_world(
        "suitcase", seed=seed, faults=faults, detector="oracle"
    ) as world:
        report = run_in_world(
            scenario("suitcase"), world, seed, "absolute", trace=trace
        )
        return report, faced(world), world.labelled, trace


def goal_status(report, atom: str) -> str:
    return next(g.status for g in report.goal if g.atom == atom)


def test_a_spurious_anchor_is_detected_again_before_the_label_is_trusted():
    # seed 9, one false positive per image: c's anchor goes onto a spurious
    # percept, so the end check cannot read the label there; c is detected
    # again in a fresh image and its label read on the real case.
    report, before, labelled, trace = suitcase_run(9, false_positives=1.0)
    assert report.success, report.reason
    assert before == labelled == "c"
    assert goal_status(report, "white-label c") == "sensed"
    assert any(r.get("redetected") == "c" for r in trace.of_kind("verify"))


def test_a_label_turned_away_is_read_from_another_viewpoint():
    # seed 13, default settings: the robot reaches c from b's side and sees its
    # label face at more than the camera's 50 degrees; it reads it from the side.
    report, before, labelled, trace = suitcase_run(13)
    assert report.success, report.reason
    assert before == labelled == "c"
    assert goal_status(report, "white-label c") == "sensed"
    assert any("viewpoint" in r for r in trace.of_kind("verify"))
    assert report.mv_operations == 3  # verification's images are counted apart


def test_a_suitcase_missed_in_one_image_is_looked_for_in_a_fresh_one():
    # seed 14, noise x2, miss 0.3: Find misses b in the current image; it takes
    # fresh images, and a replan never looks at the image that missed b again.
    # Where the robot then stands, the part of b's front where a label would
    # be is below the image: the reader says nothing, and the run says so.
    report, before, labelled, _ = suitcase_run(14, noise_scale=2.0, miss=0.3)
    if report.success:
        assert before == labelled
    else:
        assert "could not measure white-label b" in report.reason


def test_detecting_again_after_a_reacquire_keeps_the_timeline_in_order():
    # seed 40, noise x2, miss 0.3: an anchor reacquired after the last track is
    # predicted past the image's time by the next track; the end check's fresh
    # Find of it must keep the anchor's timeline in order (times never go back).
    report, before, labelled, trace = suitcase_run(40, noise_scale=2.0, miss=0.3)
    assert report.success, report.reason
    assert before == labelled
    assert any(r.get("redetected") for r in trace.of_kind("verify"))


@pytest.mark.parametrize("seed", [15, 21])
def test_the_last_approach_is_measured_before_success_is_reported(seed):
    # noise x3: the label is read, but odometry and one noisy detection leave
    # the robot off its stand-off or its bearing; the pose is measured over
    # fresh images and corrected before reporting.
    report, before, labelled, trace = suitcase_run(seed, noise_scale=3.0)
    assert report.success, report.reason
    assert before == labelled
    assert any(r.get("settled") == labelled for r in trace.of_kind("verify"))


def test_a_label_unreadable_from_the_stand_off_is_read_from_a_nearer_one():
    # seed 9271, every knob: the plan's own observe stands at b's stand-off
    # already and cannot measure the label there (a noisy image); it reads
    # again from 0.8 of the stand-off, on the line of sight, and the run ends
    # before the labelled case.
    report, before, labelled, trace = suitcase_run(
        9271, noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    assert report.success, report.reason
    assert before == labelled


def test_a_target_seen_in_one_final_image_is_looked_at_again():
    # seed 9224, every knob (noise x3, miss 0.3, failure 0.2, false positives
    # 1): of the three images that measure the last approach, one showed the
    # case. One image is no measurement: more are taken, and the robot stands
    # before the case they place, or the run does not claim it does.
    report, before, labelled, trace = suitcase_run(
        9224, noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    assert not (report.success and before != labelled), "a false success"
    settles = [r for r in trace.of_kind("verify") if "settle" in r]
    assert settles[0]["images"] > 3
    if report.success:
        assert settles[-1]["seen"] >= 2
    else:
        assert "is not measured" in report.reason


@pytest.mark.parametrize("seed", [28, 40])
def test_the_chocolate_sensed_coffee_too_is_told_apart_by_comparison(seed):
    # seeds 28 and 40, noise x2 + miss 0.3: a biased unit reads the chocolate
    # "coffee" (0.71-0.85) as well as the coffee cup; the uniqueness check
    # compares the two cups' mean log-odds and takes the coffee cup, reported
    # inferred by comparison, never sensed.
    report, held, coffee_in, trace = coffee_run(seed, noise_scale=2.0, miss=0.3)
    assert report.success, report.reason
    assert held == coffee_in
    goal = {g.atom: g.to_json() for g in report.goal}
    assert goal["coffee the-coffee-cup"]["source"] == "inferred by comparison"
    assert goal["coffee the-coffee-cup"]["status"] == "inferred"
    compared = [r for r in trace.of_kind("hypothesis") if "compared" in r]
    assert compared and compared[-1]["chosen"] is not None
    sensed = {a for r in trace.of_kind("branch") for a, v in r["observed"].items() if v}
    assert len(sensed) >= 2  # both cups were sensed coffee


#: Every knob at once: noise x3, miss 0.3, failure 0.2, one false positive an image.
EVERY_KNOB = {
    "noise_scale": 3.0,
    "miss": 0.3,
    "detection_failure": 0.2,
    "false_positives": 1.0,
}


def _sensed_coffee(report) -> bool:
    return any(
        g.atom == "coffee the-coffee-cup" and g.status == "sensed" for g in report.goal
    )


@pytest.mark.parametrize(
    "seed, knobs, detector",
    [
        # noise x3: both cups read "not coffee", the comparison takes the one
        # the nose stood at, and a noisy image then places the other cup as
        # near that place as the cup itself
        (9418, {"noise_scale": 3.0}, "oracle"),
        # the chosen cup's percept is from an image two moves old, in a pose
        # belief that has turned 0.2 rad since
        (9448, EVERY_KNOB, "oracle"),
        # after the approach the candidate's anchor went onto the look-alike
        # 0.2 m from where the nose stood
        (9449, EVERY_KNOB, "oracle"),
    ],
)
def test_the_cup_grasped_is_the_one_its_readings_were_taken_at(seed, knobs, detector):
    report, held, coffee_in, trace = coffee_run(seed, detector=detector, **knobs)
    assert not (report.success and held != coffee_in), "a false success"
    assert not (_sensed_coffee(report) and held != coffee_in), "a false claim"
    if not report.success:
        assert "coffee" not in (held or "")
        assert report.reason


def test_the_cup_read_is_looked_for_where_the_nose_stood():
    # seed 9458, noise x3, pixel detector: it places the chocolate cup 0.1 m
    # from the place smelled, the coffee cup 0.16 m. The robot turns toward
    # the place read and grasps the one cup its fresh images show there, not
    # the look-alike.
    report, held, coffee_in, trace = coffee_run(
        9458, detector="pixels", noise_scale=3.0
    )
    assert not (report.success and held != coffee_in), "a false success"
    assert report.success, report.reason
    assert held == coffee_in
    turned = [r for r in trace.of_kind("event") if r["event"] == "robot_turned"]
    assert turned
