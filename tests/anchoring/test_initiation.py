"""M-of-N track initiation: the rule's properties, and Reacquire confirmed by it."""

import numpy as np
import pytest
from anchoring_cases import cup, scene_grounding
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.anchor import AnchorStatus
from anchoring.description import the
from anchoring.find import find
from anchoring.initiation import Confirmation, Tentative, alive, confirmed
from anchoring.manager import Anchoring
from anchoring.reacquire import ReacquireParams, reacquire_confirmed
from anchoring.track import TrackParams, track

G = scene_grounding()
TWO_OF_THREE = ReacquireParams(confirmation=Confirmation(2, 3))

rules = st.integers(1, 5).flatmap(
    lambda n: st.integers(1, n).map(lambda m: Confirmation(m, n))
)
records = st.lists(st.booleans(), max_size=8).map(lambda r: (True, *r))


@settings(max_examples=300, deadline=None)
@given(rule=rules, record=records)
def test_confirmed_exactly_when_m_of_the_first_n_frames_hit(rule, record):
    assert confirmed(record, rule) == (sum(record[: rule.frames]) >= rule.hits)
    if len(record) >= rule.frames:
        # After N frames a tentative is decided: alive only if confirmed.
        assert confirmed(record, rule) == alive(record, rule)
    if confirmed(record, rule):
        assert alive(record, rule)


@settings(max_examples=300, deadline=None)
@given(rule=rules, record=records, more=st.lists(st.booleans(), max_size=5))
def test_a_decision_never_changes_with_later_frames(rule, record, more):
    longer = (*record, *more)
    if confirmed(record, rule):
        assert confirmed(longer, rule)
    if not alive(record, rule):
        assert not alive(longer, rule) and not confirmed(longer, rule)


@settings(max_examples=100, deadline=None)
@given(n=st.integers(1, 6))
def test_one_of_n_confirms_on_the_initiating_percept(n):
    rule = Confirmation(1, n)
    assert rule.immediate and confirmed((True,), rule)


@pytest.mark.parametrize(
    "hits, frames, tentatives", [(0, 1, 4), (3, 2, 4), (1, 1, 0)]
)
def test_an_impossible_rule_is_refused(hits, frames, tentatives):
    with pytest.raises(ValueError):
        Confirmation(hits, frames, tentatives)


def test_a_tentative_starts_with_its_initiating_hit():
    anchor = find("cup", the("cup"), [cup("p0", (0.5, 0.0, 0.8))], G)
    with pytest.raises(ValueError, match="initiating hit"):
        Tentative(anchor, (False, True))
    assert Tentative(anchor).after(anchor, False).record == (True, False)


def lost_cup():
    """A cup anchor, then three seconds unseen (a walk around the room)."""
    anchor = find("cup", the("cup"), [cup("p0", (0.5, 0.0, 0.8))], G)
    return track(anchor, [], 3.0, G).anchor


def lost_manager():
    """A manager whose cup anchor was found, then predicted for three seconds."""
    manager = Anchoring(G, reacquire_params=TWO_OF_THREE)
    manager.find("cup", the("cup"), [cup("p0", (0.5, 0.0, 0.8))])
    manager.track_all([], 3.0)
    return manager


def frame(t, *positions):
    return [cup(f"c{t:.1f}-{i}", p, t) for i, p in enumerate(positions)]


def test_a_percept_not_seen_again_never_grounds_the_anchor():
    manager = lost_manager()
    spurious = manager.reacquire(frame(3.1, (0.55, 0.05, 0.8)), 0.1, ["cup"])["cup"]
    assert spurious.percept_id is None
    assert spurious.anchor.status is AnchorStatus.PREDICTED
    assert len(manager.tentatives("cup")) == 1
    for t in (3.2, 3.3, 3.4):  # nothing where it predicts its object any more
        elapsed = t - manager["cup"].time
        out = manager.reacquire(frame(t), elapsed, ["cup"])["cup"]
        assert out.percept_id is None
    assert manager["cup"].percept.id == "p0"
    assert manager.tentatives("cup") == ()


def test_a_percept_seen_again_where_predicted_grounds_the_anchor():
    manager = lost_manager()
    first = manager.reacquire(frame(3.1, (0.52, 0.0, 0.8)), 0.1, ["cup"])["cup"]
    assert first.percept_id is None
    second = manager.reacquire(frame(3.2, (0.52, 0.0, 0.8)), 0.1, ["cup"])["cup"]
    assert second.percept_id == "c3.2-0"
    assert second.anchor.status is AnchorStatus.GROUNDED
    assert manager.tentatives("cup") == ()


#: A false positive inside Reacquire's gate, but too far for the cup to be seen
#: there again one frame later.
SPURIOUS = (1.2, 0.6, 0.8)


def test_the_real_object_is_confirmed_beside_a_spurious_tentative():
    manager = lost_manager()
    manager.reacquire(frame(3.1, SPURIOUS), 0.1, ["cup"])
    assert manager.tentatives("cup")
    appears = manager.reacquire(frame(3.2, (0.5, 0.0, 0.8)), 0.1, ["cup"])["cup"]
    assert appears.percept_id is None  # two tentatives now, neither confirmed
    assert len(manager.tentatives("cup")) == 2
    out = manager.reacquire(frame(3.3, (0.5, 0.0, 0.8)), 0.1, ["cup"])["cup"]
    assert out.percept_id == "c3.3-0"
    assert np.allclose(out.anchor.position[:2], (0.5, 0.0), atol=0.02)


def test_one_of_one_is_reacquire_as_before():
    lost = lost_cup()
    percepts = frame(3.1, (0.52, 0.0, 0.8))
    outcomes, tentatives = reacquire_confirmed(
        [lost], {}, percepts, 0.1, G, ReacquireParams(), TrackParams()
    )
    assert outcomes[0].percept_id == "c3.1-0" and tentatives == {}
    assert outcomes[0].anchor.status is AnchorStatus.GROUNDED


def test_a_grounding_by_find_drops_the_tentatives():
    manager = lost_manager()
    manager.reacquire(frame(3.1, (0.52, 0.0, 0.8)), 0.1, ["cup"])
    assert manager.tentatives("cup")
    manager.find("cup", the("cup"), frame(3.2, (0.52, 0.0, 0.8)))
    assert manager.tentatives("cup") == ()
