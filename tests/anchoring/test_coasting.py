"""Track after coasting: a hit on an anchor predicted for a while is confirmed first."""

from anchoring_cases import cup, scene_grounding
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.anchor import AnchorStatus
from anchoring.description import the
from anchoring.initiation import Confirmation
from anchoring.manager import Anchoring
from anchoring.reacquire import ReacquireParams
from anchoring.track import TrackParams

G = scene_grounding()
RULE = ReacquireParams(confirmation=Confirmation(2, 3))
COAST = TrackParams(reconfirm_after=0.3)
AT = (0.5, 0.0, 0.8)


def coasting_manager(track_params=COAST, frames=4):
    """A cup found, tracked twice (a Track hit last), then predicted ``frames`` x 0.1 s."""
    manager = Anchoring(G, track_params=track_params, reacquire_params=RULE)
    manager.find("cup", the("cup"), [cup("p0", AT)])
    for i in (1, 2):
        manager.track_all([cup(f"t{i}", AT)], 0.1)
    for _ in range(frames):
        manager.track_all([], 0.1)
    return manager


def test_without_the_rule_a_hit_after_coasting_is_taken_at_once():
    manager = coasting_manager(TrackParams())
    out = manager.track_all([cup("q", AT)], 0.1)["cup"]
    assert out.anchor.status is AnchorStatus.TRACKED and out.percept_id == "q"


def test_a_hit_after_coasting_waits_for_its_confirmation():
    manager = coasting_manager()
    first = manager.track_all([cup("q1", AT)], 0.1)["cup"]
    assert first.anchor.status is AnchorStatus.PREDICTED and first.percept_id is None
    assert len(manager.tentatives("cup")) == 1
    second = manager.track_all([cup("q2", AT)], 0.1)["cup"]
    assert second.anchor.status is AnchorStatus.TRACKED
    assert second.percept_id == "q2" and manager.tentatives("cup") == ()


def test_a_percept_that_does_not_persist_never_grounds_the_anchor():
    manager = coasting_manager()
    manager.track_all([cup("spurious", AT)], 0.1)
    for _ in range(3):
        out = manager.track_all([], 0.1)["cup"]
        assert out.anchor.status is AnchorStatus.PREDICTED
    assert manager.tentatives("cup") == ()  # dropped once 2 of 3 could not be met


def test_one_image_offered_twice_is_one_frame_of_the_confirmation():
    """Track then Reacquire on the same image: its percept starts a tentative once.

    The executor tracks the live anchors on a new image and then reacquires a
    predicted one on that image's percepts; counting the image twice would let a
    single false positive confirm 2 of 3 and ground the anchor.
    """
    manager = coasting_manager()
    image = [cup("spurious", AT)]
    first = manager.track_all(image, 0.1)["cup"]
    assert first.anchor.status is AnchorStatus.PREDICTED
    again = manager.reacquire(image, 0.0, ["cup"])["cup"]
    assert again.anchor.status is AnchorStatus.PREDICTED and again.percept_id is None
    assert [t.record for t in manager.tentatives("cup")] == [(True,)]
    for _ in range(2):  # the false positive is not there again
        out = manager.track_all([], 0.1)["cup"]
        assert out.anchor.status is AnchorStatus.PREDICTED
    assert manager.tentatives("cup") == ()
    assert manager["cup"].percept is not None
    assert manager["cup"].percept.id == "t2"  # still the last true hit


def test_a_hit_in_the_next_image_confirms_the_tentative():
    manager = coasting_manager()
    image = [cup("q1", AT)]
    manager.track_all(image, 0.1)
    manager.reacquire(image, 0.0, ["cup"])
    out = manager.track_all([cup("q2", AT)], 0.1)["cup"]
    assert out.anchor.status is AnchorStatus.TRACKED and out.percept_id == "q2"


def test_a_short_gap_is_tracked_through_at_once():
    manager = coasting_manager(frames=1)  # 0.1 s unseen, below reconfirm_after
    out = manager.track_all([cup("q", AT)], 0.1)["cup"]
    assert out.anchor.status is AnchorStatus.TRACKED and out.percept_id == "q"


def test_right_after_find_a_hit_is_taken_at_once():
    """Find's grounding is not a Track hit: the motion is not yet known."""
    manager = Anchoring(G, track_params=COAST, reacquire_params=RULE)
    manager.find("cup", the("cup"), [cup("p0", AT)])
    for _ in range(4):
        manager.track_all([], 0.1)
    out = manager.track_all([cup("q", AT)], 0.1)["cup"]
    assert out.anchor.status is AnchorStatus.TRACKED


@settings(max_examples=60, deadline=None)
@given(hits=st.lists(st.booleans(), min_size=1, max_size=7))
def test_grounded_at_the_first_hit_with_another_in_the_two_frames_before(hits):
    """After coasting, frame i grounds the anchor iff it hits and frame i-1 or i-2 did."""
    expected = next(
        (
            i
            for i, hit in enumerate(hits)
            if hit and any(hits[j] for j in range(max(i - 2, 0), i))
        ),
        None,
    )
    manager = coasting_manager()
    grounded = None
    for i, hit in enumerate(hits):
        out = manager.track_all([cup(f"h{i}", AT)] if hit else [], 0.1)["cup"]
        if out.anchor.status is AnchorStatus.TRACKED:
            grounded = i
            break
    assert grounded == expected
