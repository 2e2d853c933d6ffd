import numpy as np
import pytest
from anchoring_cases import COFFEE, cup, scene_grounding, suitcase
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.anchor import AnchorStatus
from anchoring.description import the
from anchoring.find import Ambiguous, NotFound, SpatialPrior
from anchoring.manager import Anchoring, AnchoringSnapshot, EventKind
from anchoring.percept import InvalidPerceptError
from anchoring.predicates import UnknownPredicateError


def manager_with_events(**kw):
    manager = Anchoring(scene_grounding(), **kw)
    events = []
    manager.subscribe(events.append)
    return manager, events


def test_find_track_and_lose_publish_events_and_history():
    manager, events = manager_with_events()
    anchor = manager.find("mycup", the("cup"), [cup("p0", [0.5, 0.0, 0.8])])
    assert manager["mycup"] is anchor and "mycup" in manager
    manager.track_all([cup("p1", [0.5, 0.0, 0.8], 0.1)], 0.1)
    manager.track_all([], 0.1)
    kinds = [e.kind for e in events]
    assert kinds == [EventKind.FOUND, EventKind.TRACKED, EventKind.PREDICTED]
    history = manager.history("mycup")
    assert len(history) == 3
    assert history.at(0.05).percept.id == "p0"
    assert history.at(0.15).percept.id == "p1"
    assert history.at(0.25).status is AnchorStatus.PREDICTED
    assert history.at(-1.0) is None


def test_find_with_a_prior_takes_the_look_alike_near_it():
    manager = Anchoring(scene_grounding())
    cups = [cup("p1", [1.0, 0.2, 0.8]), cup("p2", [1.0, -0.2, 0.8])]
    prior = SpatialPrior(np.array([1.0, -0.25]), np.eye(2) * 0.01)
    result = manager.find("mycup", the("cup"), cups, prior=prior)
    assert result.percept.id == "p2" and manager["mycup"] is result


def test_ambiguous_and_not_found_are_published_and_nothing_is_anchored():
    manager, events = manager_with_events()
    cups = [cup("p1", [1.0, 0.2, 0.8]), cup("p2", [1.0, -0.2, 0.8])]
    result = manager.find("mycup", the("cup", "coffee"), cups)
    assert isinstance(result, Ambiguous)
    assert isinstance(manager.find("car", the("car"), cups), NotFound)
    assert [e.kind for e in events] == [EventKind.AMBIGUOUS, EventKind.NOT_FOUND]
    assert events[0].detail is result and events[0].anchor is None
    assert "mycup" not in manager and dict(manager.anchors) == {}
    with pytest.raises(KeyError, match="not anchored"):
        manager["mycup"]
    with pytest.raises(KeyError, match="not anchored"):
        manager.history("mycup")


def test_subscription_filters_and_unsubscribes():
    manager = Anchoring(scene_grounding())
    found = []
    cancel = manager.subscribe(found.append, kinds=[EventKind.FOUND])
    manager.find("a", the("cup"), [cup("p0", [0.0, 0.0, 0.0])])
    manager.track_all([], 0.1)
    cancel()
    manager.find("b", the("cup"), [cup("p1", [1.0, 0.0, 0.0])])
    assert [e.symbol for e in found] == ["a"]


def test_exclude_anchored_percepts_in_find():
    manager = Anchoring(scene_grounding())
    cups = [cup("p1", [1.0, 0.2, 0.8]), cup("p2", [1.0, -0.2, 0.8])]
    manager.find("cup1", the("cup", "coffee"), cups[:1])
    second = manager.find("cup2", the("cup"), cups, exclude_anchored=True)
    assert second.percept.id == "p2"


def test_vetoes_are_published():
    def no_suitcases_far_away(anchor, p):
        return "too far" if p.position()[0] > 0.005 else None

    manager, events = manager_with_events(constraints=[no_suitcases_far_away])
    manager.find("B", the("suitcase"), [suitcase("p", [0, 0, 0], 0.3, [0, 0, 0.1])])
    manager.track_all([suitcase("q", [0.01, 0, 0], 0.3, [0, 0, 0.1], 0.1)], 0.1)
    vetoed = [e for e in events if e.kind is EventKind.VETOED]
    assert len(vetoed) == 1 and vetoed[0].detail.reason == "too far"
    assert manager["B"].status is AnchorStatus.PREDICTED


def test_bad_input_loses_nothing_already_anchored():
    manager = Anchoring(scene_grounding())
    manager.find("mycup", the("cup"), [cup("p0", [0.5, 0.0, 0.8])])
    before = manager.snapshot()
    p = cup("dup", [0.5, 0.0, 0.8], 0.1)
    with pytest.raises(InvalidPerceptError, match="twice"):
        manager.track_all([p, p], 0.1)
    with pytest.raises(ValueError, match="dt must be"):
        manager.track_all([], -0.1)
    with pytest.raises(ValueError, match="3D"):
        manager.track_all([cup("flat", [0.5, 0.0], 0.1)], 0.1)
    with pytest.raises(UnknownPredicateError, match="'hot'"):
        manager.find("other", the("cup", "hot"), [p])
    with pytest.raises(KeyError):
        manager.reacquire([], 1.0, symbols=["nobody"])
    assert manager["mycup"] is before.anchors["mycup"]
    assert len(manager.history("mycup")) == 1


def test_snapshot_and_restore():
    manager, events = manager_with_events()
    manager.find("mycup", the("cup"), [cup("p0", [0.5, 0.0, 0.8], odour=COFFEE)])
    snap = manager.snapshot()
    assert isinstance(snap, AnchoringSnapshot)
    manager.invalidate("mycup", 2.0, "the user moved it")
    assert manager["mycup"].status is AnchorStatus.OBSOLETE
    assert (
        events[-1].kind is EventKind.OBSOLETE
        and events[-1].detail == "the user moved it"
    )
    assert manager.track_all([], 0.1) == {}  # obsolete anchors are not tracked
    manager.restore(snap)
    restored = manager["mycup"]
    assert restored.status is AnchorStatus.GROUNDED and restored.time == 2.0
    np.testing.assert_array_equal(restored.position, [0.5, 0.0, 0.8])
    assert events[-1].kind is EventKind.RESTORED
    with pytest.raises(ValueError, match="before"):
        manager.invalidate("mycup", 1.0, "late")
    with pytest.raises(TypeError):
        snap.anchors["x"] = restored  # type: ignore[index]


def test_reacquire_default_targets_lost_anchors_and_publishes_reacquired():
    manager, events = manager_with_events()
    manager.find("mycup", the("cup"), [cup("p0", [0.5, 0.0, 0.8])])
    manager.find("other", the("cup"), [cup("p1", [1.5, 0.0, 0.8])])
    manager.track_all([cup("q1", [1.5, 0.0, 0.8], 0.1)], 0.1)
    outcomes = manager.reacquire([cup("r", [0.5, 0.01, 0.8], 2.0)], 1.9)
    assert set(outcomes) == {"mycup"}
    assert events[-1].kind is EventKind.REACQUIRED and events[-1].symbol == "mycup"


def test_reacquire_after_track_all_does_not_steal_the_percept_of_a_tracked_anchor():
    manager = Anchoring(scene_grounding())
    manager.find("kept", the("cup"), [cup("p0", [0.5, 0.0, 0.8])])
    manager.find("lost", the("cup"), [cup("p1", [0.6, 0.0, 0.8])])
    manager.track_all([cup("q0", [0.5, 0.0, 0.8], 0.1)], 0.1)
    assert manager["lost"].status is AnchorStatus.PREDICTED
    same_cycle = [cup("r0", [0.5, 0.0, 0.8], 0.2)]
    manager.track_all(same_cycle, 0.1)  # "kept" takes r0
    assert manager["kept"].percept is same_cycle[0]
    outcomes = manager.reacquire(same_cycle, 0.0)
    assert outcomes["lost"].percept_id is None
    # On its own, the percept would have been reacquired by "lost".
    alone = manager.reacquire([cup("r1", [0.5, 0.0, 0.8], 0.2)], 0.0)
    assert alone["lost"].percept_id == "r1"


def test_a_prediction_for_one_reacquire_replaces_the_managers_hook():
    def nowhere(anchor, elapsed):
        return np.array([9.0, 9.0, 0.8]), np.eye(3) * 1e-4

    def here(anchor, elapsed):
        return np.array([0.5, 0.0, 0.8]), np.eye(3) * 0.01

    manager = Anchoring(scene_grounding(), prediction=nowhere)
    manager.find("mycup", the("cup"), [cup("p0", [0.5, 0.0, 0.8])])
    manager.invalidate("mycup", 1.0, "the robot moved")
    seen = [cup("r", [0.5, 0.2, 0.8], 1.0)]
    assert manager.reacquire(seen, 0.0)["mycup"].percept_id is None
    assert manager.reacquire(seen, 0.0, prediction=here)["mycup"].percept_id == "r"
    assert manager.prediction is nowhere


def test_an_empty_veto_reason_still_vetoes():
    manager, events = manager_with_events(constraints=[lambda a, p: ""])
    manager.find("B", the("cup"), [cup("p", [0, 0, 0])])
    manager.track_all([cup("q", [0, 0, 0], 0.1)], 0.1)
    (veto,) = [e.detail for e in events if e.kind is EventKind.VETOED]
    assert "vetoed by" in veto.reason


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    steps=st.lists(
        st.tuples(st.floats(0.0, 1.0), st.integers(0, 6), st.booleans()),
        min_size=1,
        max_size=8,
    ),
)
def test_any_sequence_of_cycles_keeps_anchors_consistent(seed, steps):
    rng = np.random.default_rng(seed)
    manager = Anchoring(scene_grounding())
    for i in range(3):
        manager.find(f"cup{i}", the("cup"), [cup(f"f{i}", rng.uniform(0, 1, 3))])
    t = 0.0
    for k, (dt, count, lost) in enumerate(steps):
        t += dt
        seen = [cup(f"s{k}-{j}", rng.uniform(0, 1, 3), t) for j in range(count)]
        outcomes = manager.reacquire(seen, dt) if lost else manager.track_all(seen, dt)
        used = [o.percept_id for o in outcomes.values() if o.percept_id is not None]
        assert len(used) == len(set(used))  # no percept feeds two anchors
        for anchor in manager.anchors.values():
            assert 0.0 <= anchor.accuracy <= 1.0
            assert anchor.time_grounded <= anchor.time
            P = anchor.state.P
            np.testing.assert_allclose(P, P.T, atol=1e-12)
            assert np.linalg.eigvalsh(P).min() >= -1e-12
