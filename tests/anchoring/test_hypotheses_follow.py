"""Hypotheses carried across cycles: fresh percept ids, the same objects."""

import pytest
from anchoring_cases import CHOCOLATE, COFFEE, cup, scene_grounding
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.description import the
from anchoring.find import find_hypotheses
from anchoring.hypotheses import HypothesisStatus
from anchoring.hypotheses_follow import follow

G = scene_grounding()
COFFEE_CUP = the("cup", "coffee")


def first():
    return find_hypotheses(
        "c", COFFEE_CUP, [cup("a1", [1.0, 0.2, 0.8]), cup("a2", [1.0, -0.2, 0.8])], G
    )


def test_new_percepts_take_over_their_candidates_and_keep_the_order():
    moved = [cup("b2", [1.01, -0.19, 0.8]), cup("b1", [0.99, 0.21, 0.8])]
    after = follow(first(), moved, G)
    assert after.ids == ("b1", "b2")  # ranks kept: a1's successor first
    assert after.status is HypothesisStatus.HYPOTHESIS


def test_a_smell_on_the_new_view_prunes_or_grounds():
    smelled = [
        cup("b1", [1.0, 0.2, 0.8], odour=CHOCOLATE),
        cup("b2", [1.0, -0.2, 0.8], odour=COFFEE),
    ]
    after = follow(first(), smelled, G)
    assert after.ids == ("b2",) and after.pruned == {"a1"}
    assert after.status is HypothesisStatus.GROUNDED


def test_an_unseen_candidate_is_kept_and_a_new_one_added():
    after = follow(
        first(), [cup("b1", [1.0, 0.2, 0.8]), cup("far", [3.0, 2.0, 0.8])], G
    )
    assert after.ids == ("b1", "a2", "far")


def test_motion_blur_widens_the_gate():
    shifted = [cup("b1", [1.15, 0.2, 0.8])]
    assert "b1" not in follow(first(), shifted, G).ids[:2]  # a new candidate
    assert follow(first(), shifted, G, moved_std=0.1).ids[0] == "b1"


def test_bad_gate_is_refused():
    with pytest.raises(ValueError, match="gate_probability"):
        follow(first(), [], G, gate_probability=1.0)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.booleans()), max_size=4)
)
def test_following_never_loses_a_candidate_without_contrary_evidence(points):
    percepts = [
        cup(f"n{i}", [x, y, 0.8], odour=COFFEE if smell else None)
        for i, (x, y, smell) in enumerate(points)
    ]
    held = first()
    after = follow(held, percepts, G)
    # Only coffee or no smell was observed: nothing contradicts any candidate.
    assert len(after) >= len(held) and not after.pruned
    for h in after.candidates:
        assert 0.0 <= h.match.necessity <= h.match.possibility <= 1.0
