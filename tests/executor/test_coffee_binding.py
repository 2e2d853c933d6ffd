"""End to end: the cup of coffee is bound only to what the nose and the camera show.

Each case runs the coffee scenario through the sweep's own runner and scores
every claim on the world's evaluator-only truth
(:mod:`executor.experiments.robustness`): the run is a true success or an
honest failure, and no goal atom it reports sensed is false. The seeds are
development seeds and failures the sweeps found; each case names what went wrong
in it when the binding trusted too little evidence. The cases are the oracle
detector's (its draws made them on these seeds and knobs), and their runs use
it, except those a case names as the pixel detector's.
"""

from __future__ import annotations

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import Task, run_task
from executor.scenarios import scenario

HONEST = ("true_success", "honest_failure")
ORACLE = (("detector", "oracle"),)


def _run(seed: int, **knobs) -> dict:
    row = run_task(Task(scenario("coffee"), seed, Condition(**knobs), settings=ORACLE))
    assert row["outcome"] in HONEST, row
    assert row["false_claims"] == [], row
    assert row["denied"] == "", row
    return row


def test_a_cup_seen_again_from_close_by_is_smelled_again_there() -> None:
    # Noise x3: the cup of coffee, placed 0.24 m off from afar, smelled of clean
    # air from the stand-off of that estimate; the camera saw it again from
    # there, at a better place. It is smelled again from there, not skipped,
    # and the chocolate (read "coffee" five times) is not taken.
    _run(9125, noise_scale=3.0)


def test_a_referent_by_elimination_that_smells_of_nothing_is_not_inferred() -> None:
    # Noise x4: the coffee read "not coffee" (the unit's bias) and the
    # chocolate, singled out by the oneof, smelled of nothing there: the
    # chocolate was inferred to be the coffee and grasped. Not seen where it
    # was either, the candidates are found and smelled anew; the nose tells
    # them apart no better, and the replan finds the cup anew once more, from
    # where the robot stands then: those readings hold the coffee.
    row = _run(9128, noise_scale=4.0)
    assert row["outcome"] == "true_success", row


def test_a_cup_sensed_coffee_is_told_apart_from_an_undecided_one() -> None:
    # Noise x4: the coffee's readings decided nothing, the chocolate's read
    # "coffee"; one sensed true is not the only one while the other may be.
    # The replan finds the cup anew, and those readings hold the coffee.
    row = _run(6037, noise_scale=4.0)
    assert row["outcome"] == "true_success", row


def test_cups_moved_unseen_are_found_anew_before_the_grasp() -> None:
    # Both cups moved while the robot looked elsewhere (0.37 m and 0.62 m):
    # the chocolate ended where the coffee had been smelled, and the robot
    # took it. The cup sensed is looked for at its place before it is bound;
    # not there, the candidates are found and smelled anew.
    row = _run(9140, disturb="move", disturb_rate=1.0)
    assert len(row["disturbances"]) == 2, row
    assert row["outcome"] == "true_success", row


def test_a_referent_moved_away_is_found_anew() -> None:
    # The cup of coffee was moved 0.41 m while the robot smelled the other:
    # where the oneof placed it, the nose smells nothing and the camera sees
    # nothing. The candidates are found anew instead of failing for good.
    row = _run(9117, disturb="move", disturb_rate=1.0)
    assert row["outcome"] == "true_success", row


def test_the_cup_bound_is_the_one_the_nose_was_sent_to() -> None:
    # Noise x3, misses, failures, false positives: the nose was sent to a far
    # estimate between the cups and smelled the coffee; tracked after, the
    # candidate's anchor went to the chocolate 0.19 m away, and the comparison's
    # choice was bound to that percept and grasped.
    _run(
        9143,
        noise_scale=3.0,
        miss=0.3,
        detection_failure=0.2,
        false_positives=1.0,
    )


def test_a_cup_found_anew_is_not_hidden_by_its_candidates_anchors() -> None:
    # Noise x2, misses: the cup of coffee, sensed, was seen 0.17 m off its
    # sensed place from the next stand-off and refused; found anew, it was
    # left out of Find because the disambiguation's candidates still claimed
    # its place, and the run searched the room and failed.
    row = _run(9122, noise_scale=2.0, miss=0.3)
    assert row["outcome"] == "true_success", row
    assert row["verification"]["rechecks"] == 1, row


def test_a_cup_read_coffee_where_it_could_not_be_placed_is_not_ruled_out() -> None:
    # Noise x4, one cup in view after a failed grasp: the coffee read "coffee"
    # three times but nothing was seen where it was smelled; the chocolate,
    # read "coffee" as well, was taken for the only one and reported sensed.
    _run(9100, noise_scale=4.0)


def test_a_cup_seen_again_beside_its_close_estimate_is_not_a_second_candidate() -> None:
    # Noise x2, misses, failures: one cup in view, smelled "coffee"; the search
    # saw it again 0.16 m from where it was found from afar (0.10 m from where
    # the camera placed it from close by) and took it for the other cup: two
    # candidates read coffee, not told apart, and the run failed.
    row = _run(9132, noise_scale=2.0, miss=0.3, detection_failure=0.2)
    assert row["outcome"] == "true_success", row


def test_a_cup_unique_only_beside_one_taken_for_spurious_is_not_sensed() -> None:
    # Noise x4: the chocolate read "coffee"; the cup of coffee, placed far off
    # from afar, smelled of clean air there and was not seen at either of its
    # places, so it was taken for a spurious percept and the chocolate
    # reported sensed to be the cup of coffee (a false claim).
    _run(9125, noise_scale=4.0)


def test_a_cup_read_coffee_is_told_apart_from_an_undecided_one_seen_alone() -> None:
    # Noise x3, found anew after a recheck with one cup in view: the chocolate
    # read "coffee" three times, the next candidate's readings decided
    # nothing, and the chocolate was inferred to be the cup of coffee and
    # grasped.
    _run(8002, noise_scale=3.0)


def test_cups_swapped_between_their_smells_are_smelled_again_and_told_apart() -> None:
    # Swaps at one a run: the robot smelled the first cup while a person stood
    # before the camera, the person swapped the cups, and the second cup read
    # coffee too. The first cup's readings are of the object that stands at the
    # second's place now: both are smelled again, and the readings of the cups as
    # they stand single out the coffee.
    row = _run(9104, disturb="swap", disturb_rate=1.0)
    assert row["disturbances"], row
    assert row["outcome"] == "true_success", row
    assert row["verification"]["rechecks"] >= 1, row


def test_cups_swapped_again_while_they_are_smelled_again_are_found_anew() -> None:
    # The person swaps the cups four times: every round of smelling again
    # leaves one reading older than a swap, and the readings do not agree. Once
    # the swaps stop, the rounds of comparison smell both cups as they stand,
    # and the cup chosen so, out of sight with its look-alike since, is
    # verified anew before the grasp: what is reported sensed is of the cups
    # as they stand (_run checks no claim is false).
    row = _run(9120, disturb="swap", disturb_rate=1.0)
    assert len(row["disturbances"]) == 4, row
    assert row["verification"]["rechecks"] >= 4, row


def test_a_cup_the_tracker_still_sees_is_not_pruned_for_clean_air() -> None:
    # All knobs at once: the coffee smelled of clean air from a stand-off, and
    # the looks at its place placed it 0.15 m or more off (noise x3), so it was
    # pruned as no cup at all; the chocolate read coffee and was grasped with
    # coffee reported inferred. An image of the looks fed the cup's anchor: it
    # is still there, smelled once more, and read coffee too.
    row = _run(
        9219, noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    assert not row["success"], row


def test_a_cup_the_candidates_anchor_went_onto_is_still_smelled() -> None:
    # Noise x2, misses, one cup in view: the nose stood at the chocolate and
    # read "coffee" three times; the candidate's anchor had gone 0.25 m onto
    # the other cup meanwhile and, claiming it, hid it from the search. The
    # chocolate was grasped, coffee reported inferred.
    row = _run(9259, noise_scale=2.0, miss=0.3)
    assert row["verification"]["sensing"] == 2, row


def test_a_cup_unique_beside_a_spurious_one_is_compared_with_one_searched_for() -> None:
    # All knobs: a false positive and the chocolate were the candidates; the
    # false positive smelled of nothing and was pruned (not seen from further
    # back either), the chocolate read "coffee", and was taken with the cup of
    # coffee, never seen, left out. The cups are searched for and compared.
    row = _run(
        9259, noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    assert row["verification"]["sensing"] >= 2, row


def test_one_cup_read_coffee_from_two_viewpoints_is_one_object() -> None:
    # Noise x2, misses, one cup in view: the coffee, smelled, was seen again
    # 0.22 m off from the next viewpoint and smelled as a second candidate;
    # both read coffee and could not be told apart, though the chocolate,
    # placed clearly apart, trailed both by the margin.
    row = _run(9214, noise_scale=2.0, miss=0.3)
    assert row["outcome"] == "true_success", row


def test_a_cup_smelled_twice_is_no_elimination_of_the_other() -> None:
    # Noise x2, misses, failures, found anew after a recheck: the chocolate,
    # seen from two viewpoints 0.17 m apart, was two candidates, one read
    # "not coffee", the other undecided; by elimination the undecided one
    # was taken for the coffee and grasped. Not singled out, the cup is found
    # anew on the replan, and the coffee is found and read.
    row = _run(9202, noise_scale=2.0, miss=0.3, detection_failure=0.2)
    assert row["outcome"] == "true_success", row


def test_the_cup_chosen_is_looked_for_where_it_stands() -> None:
    # Noise x2, misses: the comparison chose the first cup smelled, but the
    # robot, standing at the second one, looked for it without turning
    # toward it and failed, saying nothing was seen where it was sensed.
    row = _run(9266, noise_scale=2.0, miss=0.3)
    assert row["outcome"] == "true_success", row


def test_a_cup_singled_out_whose_readings_decided_nothing_is_bound_at_its_anchor() -> (
    None
):
    # Noise x2, misses: the chocolate read "not coffee"; sent to the coffee's
    # estimate from afar, the nose stood between the cups, 0.25 m off the
    # coffee, and its readings there decided nothing. The chocolate, the one
    # object the camera placed near where the nose stood, was bound and grasped.
    row = _run(14160, noise_scale=2.0, miss=0.3)
    assert row["outcome"] == "true_success", row


def test_more_candidates_than_cups_in_as_many_groups_are_the_cups_seen_twice() -> None:
    # Noise x2, misses: the coffee cup, placed 0.18 m apart from two
    # viewpoints, was two candidates, and with the chocolate every one of the
    # three read "not coffee" (the unit's bias): three candidates for two
    # cups ended the run. Two groups, each within its places' uncertainty and
    # apart from the other, are the two cups; their pooled readings compared,
    # the coffee is inferred and grasped.
    row = _run(14067, noise_scale=2.0, miss=0.3)
    assert row["outcome"] == "true_success", row


def test_two_cups_each_seen_twice_are_compared_on_their_pooled_readings() -> None:
    # Noise x2, misses: the coffee cup was two candidates that read "coffee"
    # (mean log-odds 2.83 and 4.39), the chocolate one that did not (-1.02);
    # the first coffee candidate did not beat the chocolate by the
    # margin on its own, and the run failed. The two groups apart are the two
    # cups; the coffee's pooled readings beat the chocolate's by the margin.
    row = _run(14084, noise_scale=2.0, miss=0.3)
    assert row["outcome"] == "true_success", row


def test_an_undecided_cup_that_is_the_held_one_seen_again_is_not_a_rival() -> None:
    # Noise x2 + miss 0.3 + failure 0.2: after a replan the coffee was sensed
    # true, a second estimate of the same cup (placed 0.19 m off, smelled
    # where the odour is faint) was left undecided, and the chocolate, found
    # beyond both, read false. Two objects of the class, three candidates: the
    # undecided one is the coffee seen again; the coffee is inferred, not
    # sensed, and grasped.
    row = _run(15435, noise_scale=2.0, miss=0.3, detection_failure=0.2)
    assert row["outcome"] == "true_success", row


def test_two_cups_within_the_anchors_uncertainty_are_no_grasp_target() -> None:
    # Noise x4: the comparison chose the coffee, but the one image taken toward
    # where it was smelled placed it 0.3 m off, between the cups; at the grasp
    # the hand camera saw both within the anchor's uncertainty and closed on
    # the one nearer that estimate, the chocolate. Two that fit, neither
    # singled out by position, are no target: the replan smells them anew.
    row = _run(9704, noise_scale=4.0)
    assert row["outcome"] == "true_success", row


def test_a_grasp_looks_again_until_its_estimate_is_within_the_arms_tolerance() -> None:
    # The pixel detector, noise x2 + misses: each grasp closed on one hand look,
    # 9 to 28 mm off the cup's axis (the gripper holds within 10 mm; two of the
    # looks, the cup partly in view, said so in their covariance), and closed on
    # nothing four times. Looks from straight above the estimate, fused, until
    # it is fine enough for the arm.
    row = run_task(
        Task(scenario("coffee"), 15458, Condition(noise_scale=2.0, miss=0.3))
    )
    assert row["outcome"] == "true_success", row


def test_a_look_alike_at_the_hand_images_edge_is_no_grasp_target() -> None:
    # The pixel detector, a cup moved unseen: the coffee gone from where the
    # nose had smelled it, the hand camera's look at the estimate showed only
    # the chocolate, cut by the image's edge 0.43 m off, its covariance vague
    # enough to pass the anchor's gate; seen whole from above it, it was
    # grasped under the coffee's identity. The sharp look is gated again.
    row = run_task(
        Task(scenario("coffee"), 9776, Condition(disturb="move", disturb_rate=1.0))
    )
    assert row["outcome"] in HONEST, row
    assert row["false_claims"] == [], row


def test_a_cup_cut_by_the_hand_images_edge_does_not_make_the_grasp_ambiguous() -> None:
    # The pixel detector, default settings: the coffee whole at the estimate,
    # the chocolate cut by the image's edge 0.45 m off with a position sd of
    # 0.3-0.5 m, within the anchor's gate by distance alone: the grasp refused
    # both as one of two it could not tell apart.
    row = run_task(Task(scenario("coffee"), 9774, Condition()))
    assert row["outcome"] == "true_success", row


def test_a_cup_out_of_sight_while_the_other_was_not_found_may_be_swapped() -> None:
    # The pixel detector, noise x3 + miss 0.3, a swap: the first image showed
    # one cup; a person stood before the camera while the nose read it
    # "coffee", then exchanged it with the other cup, which the robot had not
    # found yet. Both places then read "coffee", and the comparison chose the
    # first, the chocolate by then. A look-alike not found yet, and not in the
    # look either, may be swapped with the cup out of sight: its identity is
    # established again before the grasp.
    row = run_task(
        Task(
            scenario("coffee"),
            12552,
            Condition(noise_scale=3.0, miss=0.3, disturb="swap", disturb_rate=1.0),
        )
    )
    assert row["outcome"] == "true_success", row
    assert row["false_claims"] == [], row


def test_two_cups_read_coffee_earlier_rule_out_no_cup_left_unsensed() -> None:
    # The pixel detector, noise x4: the unit reads both cups "coffee" (the
    # first two candidates both did), and reads them so on every replan. One
    # cup read "coffee" alone with the other not found would be the chocolate,
    # taken by elimination. Once two objects read the predicate, one left
    # unsensed may read it as well: the run fails honestly, saying that
    # coffee did not tell two apart.
    row = run_task(Task(scenario("coffee"), 9785, Condition(noise_scale=4.0)))
    assert row["outcome"] == "honest_failure", row
    reason = row["reason"]
    assert (
        "coffee did not tell two objects of its class apart" in reason
        or "2 candidates read coffee, but a definite description denotes one" in reason
    ), row


def test_a_cup_not_seen_from_close_by_is_looked_for_from_further_back() -> None:
    # The pixel detector, noise x4: the approach to the coffee ended with the
    # pose 0.15 m off, the nose beyond its reach and the cup out of every image
    # turned toward its place; it was taken for a spurious percept, and the
    # chocolate, read "coffee" by this unit, inferred unique and grasped. Seen
    # again from further back, the coffee is not pruned.
    row = run_task(Task(scenario("coffee"), 17032, Condition(noise_scale=4.0)))
    assert row["outcome"] in HONEST, row
    assert row["false_claims"] == [], row


def test_two_cups_placed_near_each_other_but_read_apart_are_two_objects() -> None:
    # The pixel detector, noise x2 + miss 0.3: the camera placed the two cups
    # sensed within each other's uncertainty, so they might have been one cup
    # seen twice; but one read "coffee" and the other "chocolate", by more than
    # the grounding's margin, and a cup is not told from itself: two objects,
    # the undecided one singled out by elimination.
    row = run_task(
        Task(scenario("coffee"), 19122, Condition(noise_scale=2.0, miss=0.3))
    )
    assert row["outcome"] == "true_success", row
    assert row["false_claims"] == [], row


def test_a_verification_that_failed_is_found_anew_on_a_replan() -> None:
    # The pixel detector, noise x2 + miss 0.3: two candidates sensed, the
    # coffee's readings undecided (most could not be judged) and the camera
    # placing the two within each other's uncertainty: not singled out. The
    # replan finds the cup anew from where the robot stands, and its fresh
    # readings decide.
    row = run_task(
        Task(scenario("coffee"), 19194, Condition(noise_scale=2.0, miss=0.3))
    )
    assert row["outcome"] == "true_success", row
    assert row["replans"] >= 1, row
    assert row["verification"]["rechecks"] >= 1, row


def test_cups_whose_percepts_other_anchors_claim_are_said_not_told_apart() -> None:
    # The pixel detector, noise x4: the cups found, smelled not coffee; in the
    # search's images the detector gave both cups, but every percept lay where
    # a smelled candidate's anchor places its object (its uncertainty spans
    # both cups). The failure says so: not that the other cup is gone, nor
    # that the detector missed it (the truth checks that claim against the
    # cups the detector's percepts were).
    row = run_task(Task(scenario("coffee"), 16200, Condition(noise_scale=4.0)))
    assert row["outcome"] == "honest_failure", row
    assert "not told apart from that object" in row["reason"], row
    assert "not detected" not in row["reason"], row
    assert row["denied"] == "", row


def test_a_disambiguation_whose_smelled_cup_is_lost_is_found_anew_on_replan() -> None:
    # Pixels, noise x2: the cup smelled first is not found where it was smelled
    # (its anchor went to the look-alike), so which was smelled is not known.
    # The replan finds the cup of coffee anew: the first Find's candidates,
    # placed from a pose believed wrong since, claim no place any more, and
    # the coffee is found and smelled.
    row = run_task(Task(scenario("coffee"), 16229, Condition(noise_scale=2.0)))
    assert row["outcome"] == "true_success", row
    assert row["replans"] >= 1, row


def test_a_cup_read_coffee_beside_one_that_smelled_of_nothing_is_not_the_coffee() -> (
    None
):
    # The pixel detector, noise x4: the chocolate, read "coffee" by a biased
    # unit, and a candidate that smelled of nothing within its place's
    # uncertainty (the same cup, placed 0.2 m apart from another viewpoint);
    # the coffee cup was never in view. Nothing the robot sensed rules out
    # that the cup read coffee has a look-alike it never smelled: an honest
    # failure, not the chocolate grasped.
    row = run_task(Task(scenario("coffee"), 16287, Condition(noise_scale=4.0)))
    assert row["outcome"] == "honest_failure", row
    assert (
        "which smelled of nothing, lies within its place's uncertainty"
        in (row["reason"])
    ), row


def test_a_chosen_cup_not_seen_where_it_was_smelled_is_not_re_smelled_nearby() -> None:
    # The pixel detector, noise x4: both cups read "coffee" (a biased unit),
    # the comparison chose the coffee; back at its place no percept lay there,
    # and the one nearest it, within the place's uncertainty, was the
    # chocolate. Reading "coffee" there again tells nothing apart: the
    # candidates are found anew, and the run fails rather than grasp it.
    row = run_task(Task(scenario("coffee"), 16308, Condition(noise_scale=4.0)))
    assert row["outcome"] == "honest_failure", row
    assert row["replans"] >= 1, row
    assert row["denied"] == "", row


def test_candidates_within_each_others_uncertainty_are_not_every_object_sensed() -> (
    None
):
    # The pixel detector, noise x4, one cup in view at a time: two objects
    # read coffee earlier in the run; at the end, one candidate read coffee
    # and one beside it (0.26 m off, within its place's uncertainty) read
    # not coffee. The two may be one cup seen twice, the other cup never
    # sensed: the readings do not single the referent out.
    row = run_task(Task(scenario("coffee"), 16341, Condition(noise_scale=4.0)))
    assert row["outcome"] == "honest_failure", row
    assert "coffee did not tell two objects of its class apart" in row["reason"], row


def test_a_cup_not_told_apart_earlier_keeps_a_later_lone_reading_from_the_referent() -> (
    None
):
    # The pixel detector, noise x3 + miss 0.3 + failure 0.2 + false positives
    # 1: a cup found by a search was not told apart from the one read coffee
    # (the comparison within the margin); on the replan only the chocolate,
    # read "coffee" by a biased unit, and spurious percepts that smelled of
    # nothing were found. The cup not sensed since may be the referent: an
    # honest failure, not the chocolate grasped.
    knobs = Condition(
        noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    row = run_task(Task(scenario("coffee"), 15048, knobs))
    assert row["outcome"] == "honest_failure", row
    assert "coffee did not tell two objects of its class apart" in row["reason"], row
