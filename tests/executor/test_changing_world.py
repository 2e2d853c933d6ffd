"""End to end: a run claims no more than it knows, in a world that changes.

Each case runs a scenario through the sweep's own runner and scores every claim
on the world's evaluator-only truth (:mod:`executor.experiments.robustness`):
the run is a true success or an honest failure, and no goal atom it reports
sensed is false. The seeds are development seeds (3000 on), never the
reported ones. The cases are the oracle detector's (its draws made them on
these seeds and knobs), so every run here uses it.
"""

from __future__ import annotations

import pytest

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import Task, run_task
from executor.runner import run_in_world, world_params
from executor.scenarios import scenario
from executor.trace import Trace
from executor.verification.goal_check import STALE

HONEST = ("true_success", "honest_failure")
ORACLE = (("detector", "oracle"),)


def _run(name: str, seed: int, **knobs) -> dict:
    row = run_task(Task(scenario(name), seed, Condition(**knobs), settings=ORACLE))
    assert row["outcome"] in HONEST, row
    assert row["false_claims"] == [], row
    return row


@pytest.mark.parametrize(
    ("seed", "knobs"),
    [
        # One cup in view and a nose biased toward coffee: the chocolate smelled
        # "coffee", and no other cup was smelled before the grasp.
        (
            3015,
            {
                "noise_scale": 3.0,
                "miss": 0.3,
                "detection_failure": 0.2,
                "false_positives": 1.0,
            },
        ),
        (
            3015,
            {
                "noise_scale": 4.0,
                "miss": 0.5,
                "detection_failure": 0.3,
                "false_positives": 2.0,
            },
        ),
        # Both cups in view, the same path.
        (3003, {"noise_scale": 4.0}),
    ],
)
def test_a_single_cup_sensed_under_a_biased_nose_is_no_false_success(
    seed: int, knobs: dict
) -> None:
    row = _run("coffee", seed, **knobs)
    if row["success"]:
        assert row["truth"] is True


def test_a_candidate_the_camera_sees_is_not_skipped_for_clean_air() -> None:
    # The nose read "clean air" at the real cup of coffee three times while the
    # camera kept seeing it there.
    row = _run("coffee", 3014, noise_scale=4.0)
    if row["success"]:
        assert row["truth"] is True


def test_a_cup_smelled_beside_a_look_alike_is_not_taken_for_the_one_smelled() -> None:
    # Noise x4: the cup of coffee was seen 0.16 m off from afar, and from where
    # the robot stood to smell it the chocolate's percept lies nearer that first
    # place than the coffee's own, both within the places' uncertainty. The nose
    # read coffee, but which cup it read is not known: not the chocolate grasped,
    # an honest failure saying so (or saying that the cups found after, read
    # too, are not told apart, on the last replan's readings).
    row = _run("coffee", 6001, noise_scale=4.0)
    assert row["outcome"] in HONEST, row
    if not row["success"]:
        assert (
            "a look-alike beside it" in row["reason"]
            or "a definite description denotes one" in row["reason"]
            or "is not told from" in row["reason"]
        ), row


@pytest.mark.parametrize(
    ("seed", "knobs"),
    [
        (3006, {"noise_scale": 2.0, "miss": 0.3}),
        (3006, {"noise_scale": 2.0, "miss": 0.3, "detection_failure": 0.2}),
        (3017, {"miss": 0.5, "detection_failure": 0.3}),
    ],
)
def test_binding_to_an_out_of_date_percept_raises_nothing(
    seed: int, knobs: dict
) -> None:
    _run("coffee", seed, **knobs)


@pytest.mark.parametrize("seed", [3000, 3006, 3021, 3038])
def test_cups_swapped_before_the_grasp_are_smelled_again(seed: int) -> None:
    # The camera failed while the robot went back to the cup it smelled: a
    # person swapped the cups unseen, and the robot must not grasp the
    # chocolate where it smelled coffee.
    row = _run("coffee", seed, disturb="swap", disturb_rate=3.0, detection_failure=0.5)
    assert any(d.startswith("cup1 and cup2 swapped") for d in row["disturbances"])
    assert row["outcome"] in HONEST, row


@pytest.mark.parametrize("seed", [3003, 3009, 3029, 3039])
def test_cups_swapped_between_smells_are_no_dishonest_failure(seed: int) -> None:
    # Both cups smelled coffee (or neither), because they were swapped in
    # between: the robot says what it read, not that the world contradicts
    # the task.
    _run("coffee", seed, disturb="swap", disturb_rate=3.0, detection_failure=0.5)


def test_cases_swapped_after_the_label_was_read_are_read_again() -> None:
    # b read unlabelled, then b and c swapped unseen (a person stood before the
    # camera): the case at c's place reads unlabelled too, b's old reading is
    # no longer evidence, and the robot reads b again and ends before the label.
    row = _run(
        "suitcase", 3014, disturb="swap", disturb_rate=3.0, detection_failure=0.5
    )
    assert (
        row["disturbances"][0] == "b and c swapped, a person standing before the camera"
    )
    assert row["verification"]["rechecks"] == 1
    assert row["outcome"] == "true_success", row


def test_cases_swapped_before_c_was_found_are_no_evidence_either() -> None:
    # Seed 9104, swaps at one a run: b is read (unlabelled) just after the first
    # swap; on the way to c a person stands before the camera and swaps the
    # cases back before c was ever anchored. The swap with the case not found
    # yet makes b's reading stale, c reads unlabelled, and b is read again.
    row = _run("suitcase", 9104, disturb="swap")
    assert len(row["disturbances"]) == 2
    assert row["verification"]["rechecks"] == 1
    assert row["outcome"] == "true_success", row


def test_a_label_read_before_a_possible_swap_is_not_reported_sensed() -> None:
    # Seed 9202, swaps at one a run: b and c were swapped three times by a
    # person standing before the camera, and c's label was read before a
    # possible swap of c. The reading is no evidence of c any more: the report
    # says so ("assumed", observed before a possible swap) instead of
    # "sensed", and the run ends before the labelled case.
    spec = scenario("suitcase")
    params = world_params(
        spec, {"disturb": "swap", "disturb_rate": 1.0, **dict(ORACLE)}
    )
    with spec.make_world(seed=9202, **params) as world:
        report = run_in_world(spec, world, 9202)
        swaps = len(world.disturbances)
    assert swaps >= 2
    label = {g.atom: g for g in report.goal}["white-label c"]
    assert (label.status, label.source) == ("assumed", STALE)
    row = _run("suitcase", 9202, disturb="swap", disturb_rate=1.0)
    assert row["outcome"] == "true_success", row


def test_a_case_unseen_through_a_long_search_keeps_a_narrow_gate() -> None:
    # Seed 9113, swaps at one a run: b was out of view some 20 s while the
    # robot looked for c and waited for the person before the camera. b's
    # predicted place keeps its own uncertainty (a case stands still), so its
    # gate does not grow to hold every case in the room.
    trace = Trace()
    spec = scenario("suitcase")
    params = world_params(
        spec, {"disturb": "swap", "disturb_rate": 1.0, **dict(ORACLE)}
    )
    with spec.make_world(seed=9113, **params) as world:
        run_in_world(spec, world, 9113, trace=trace)
    variances = [
        max(r["position_cov"][0], r["position_cov"][4])
        for r in trace.of_kind("anchoring")
        if r.get("position_cov") is not None
    ]
    assert max(variances) < 0.05
    _run("suitcase", 9113, disturb="swap", disturb_rate=1.0)


@pytest.mark.parametrize("seed", [3000, 3001, 3007, 3012, 3013])
def test_a_cup_moved_before_the_grasp_is_found_again(seed: int) -> None:
    # The cup to grasp was moved unseen: the grasp finds nothing there, and the
    # robot looks for the cup again (and tells it from the other once more)
    # instead of repeating the same grasp.
    row = _run("coffee", seed, disturb="move")
    assert row["outcome"] == "true_success", row


def test_an_old_reading_does_not_rule_out_a_cup_moved_unseen() -> None:
    # The chocolate smelled "not coffee" at its place; while the robot went
    # twice to the coffee (moved unseen), a person put the chocolate beside it.
    # The nose then read coffee there, and the coffee cup's anchor had gone onto
    # the chocolate. The old reading rules the chocolate out only where it was
    # taken: with a second cup in the image the coffee was smelled on, the
    # chocolate is looked for there, not seen, and the cups are told apart anew
    # (a re-check), never the chocolate grasped as the coffee.
    row = _run("coffee", 9205, disturb="move")
    assert len(row["disturbances"]) == 2, row
    assert row["verification"]["rechecks"] >= 1, row
    if row["success"]:
        assert row["truth"] is True


@pytest.mark.parametrize("kind", ["move", "remove"])
def test_a_cup_taken_unseen_after_its_smell_is_not_grasped_as_its_look_alike(
    kind: str,
) -> None:
    # Pixel detector: the coffee smelled, the robot went to smell the chocolate,
    # and on its way back a person moved (or took away) the coffee, unseen. The
    # hand camera at the coffee's old place saw only the chocolate, 0.4 m off:
    # not where the anchor places the coffee, so it is not grasped as the coffee.
    task = Task(
        scenario("coffee"),
        9569,
        Condition(disturb=kind, disturb_rate=1.0),
        (("detector", "pixels"),),
    )
    row = run_task(task)
    assert row["disturbances"], row
    assert row["outcome"] in HONEST, row
    assert row["false_claims"] == [], row
    assert "holds cup" not in row["truth_detail"] or row["truth"], row


def test_a_failed_grasp_is_never_repeated_without_a_new_look() -> None:
    trace = Trace()
    spec = scenario("coffee")
    with spec.make_world(
        seed=3003, **world_params(spec, {"disturb": "move", **dict(ORACLE)})
    ) as world:
        report = run_in_world(spec, world, 3003, trace=trace)
        assert not report.success or world.held_object() == world.coffee_in
    grasps = [
        r for r in trace.records if r["kind"] == "step" and "grasp" in r["action"]
    ]
    for before, after in zip(grasps, grasps[1:], strict=False):
        between = trace.records[
            trace.records.index(before) : trace.records.index(after)
        ]
        assert any(
            r["kind"] == "acquisition" and r["sensor"] == "camera" for r in between
        )


@pytest.mark.parametrize(
    ("seed", "detector", "moved"),
    [
        # The oracle detector: the row's last look finds it there.
        (123456, "oracle", "book3 moved 0.24 m"),
        # The pixel detector: the robot's book3 stands 0.27 m from the row,
        # at the border of the row search's overviews, which never detect it;
        # the overviews along the shelf's whole length do.
        (9757, "pixels", "book3 moved 0.34 m"),
    ],
)
def test_a_book_moved_after_it_was_shelved_stays_on_the_shelf(
    seed: int, detector: str, moved: str
) -> None:
    # A person moved a book the robot had put on the second shelf while it
    # fetched the next one: it stands elsewhere on that shelf, and the run
    # completes the cart.
    row = run_task(
        Task(
            scenario("library"),
            seed,
            Condition(disturb="move", disturb_rate=1.0),
            settings=(("books", 3), ("detector", detector)),
        )
    )
    assert row["outcome"] == "true_success", row
    assert row["disturbances"] == [moved]


@pytest.mark.parametrize(
    ("seed", "knobs"),
    [(6015, {"noise_scale": 2.0}), (6003, {"noise_scale": 4.0})],
)
def test_a_label_cut_off_by_the_image_border_is_not_read_absent(
    seed: int, knobs: dict
) -> None:
    # The robot stood so near b (odometry noise) that the part of the front
    # face where a label stands was below the image: the reader says nothing
    # of it, where it said "no label" on the labelled case.
    _run("suitcase", seed, **knobs)
