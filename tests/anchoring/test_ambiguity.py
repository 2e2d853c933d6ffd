"""Track's ambiguous frames: two alike candidates in the gate, the anchor predicted."""

import numpy as np
import pytest
from anchoring_cases import cup, scene_grounding
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.anchor import AnchorStatus
from anchoring.association import Pairs, assign_pairs, drop_ambiguous
from anchoring.cycle import CycleParams
from anchoring.description import the
from anchoring.find import find
from anchoring.track import TrackParams, track

G = scene_grounding()


@st.composite
def problems(draw):
    """Random candidate pairs (no repeats), scores in (0, 1], a closeness ratio."""
    n_rows, n_cols = draw(st.integers(1, 5)), draw(st.integers(1, 6))
    cells = draw(
        st.sets(
            st.tuples(st.integers(0, n_rows - 1), st.integers(0, n_cols - 1)),
            min_size=1,
        )
    )
    rows, cols = (np.array(v) for v in zip(*sorted(cells), strict=True))
    score = np.array(
        draw(st.lists(st.floats(0.01, 1.0), min_size=rows.size, max_size=rows.size))
    )
    ratio = draw(st.floats(0.05, 1.0))
    return Pairs(rows, cols, np.zeros(rows.size)), score, n_rows, n_cols, ratio


@settings(max_examples=300, deadline=None)
@given(problem=problems())
def test_an_anchor_is_dropped_exactly_when_a_free_rival_scores_close(problem):
    pairs, score, n_rows, n_cols, ratio = problem
    chosen = assign_pairs(pairs, 1.0 - score, n_rows, n_cols)
    out = drop_ambiguous(pairs, score, chosen, n_cols, ratio)
    taken = {int(pairs.cols[k]) for k in chosen if k >= 0}
    for anchor in range(n_rows):
        assert out[anchor] in (chosen[anchor], -1)  # nothing new is assigned
        if chosen[anchor] < 0:
            continue
        best = score[chosen[anchor]]
        rivals = [
            score[k]
            for k in range(len(pairs))
            if pairs.rows[k] == anchor and int(pairs.cols[k]) not in taken
        ]
        close = any(r >= ratio * best for r in rivals)
        assert (out[anchor] == -1) == close


@settings(max_examples=200, deadline=None)
@given(problem=problems())
def test_an_anchor_with_a_single_candidate_is_never_dropped(problem):
    pairs, score, n_rows, n_cols, ratio = problem
    chosen = assign_pairs(pairs, 1.0 - score, n_rows, n_cols)
    out = drop_ambiguous(pairs, score, chosen, n_cols, ratio)
    single = np.bincount(pairs.rows, minlength=n_rows) == 1
    assert (out[single] == chosen[single]).all()


def tracked_cup():
    return find("cup", the("cup"), [cup("p0", (0.5, 0.0, 0.8))], G)


@pytest.mark.parametrize(
    "ambiguity, status", [(0.0, AnchorStatus.TRACKED), (0.5, AnchorStatus.PREDICTED)]
)
def test_two_alike_percepts_in_the_gate_make_the_frame_ambiguous(ambiguity, status):
    params = TrackParams(cycle=CycleParams(ambiguity=ambiguity))
    pair = [cup("a", (0.51, 0.005, 0.8), 0.1), cup("b", (0.49, -0.005, 0.8), 0.1)]
    out = track(tracked_cup(), pair, 0.1, G, params)
    assert out.anchor.status is status
    assert (out.percept_id is None) == (status is AnchorStatus.PREDICTED)


def test_a_far_second_percept_leaves_the_frame_unambiguous():
    params = TrackParams(cycle=CycleParams(ambiguity=0.5))
    near, far = cup("a", (0.5, 0.0, 0.8), 0.1), cup("b", (0.75, 0.0, 0.8), 0.1)
    assert track(tracked_cup(), [far], 0.1, G, params).percept_id == "b"  # in the gate
    assert track(tracked_cup(), [near, far], 0.1, G, params).percept_id == "a"


def test_an_ambiguity_outside_zero_and_one_is_refused():
    with pytest.raises(ValueError, match="ambiguity"):
        CycleParams(ambiguity=1.5)
