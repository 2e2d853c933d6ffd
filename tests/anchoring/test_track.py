import numpy as np
import pytest
from anchoring_cases import car, cup, percept, scene_grounding

from anchoring.anchor import AnchorStatus
from anchoring.cycle import CycleParams
from anchoring.description import the
from anchoring.find import FindParams, find
from anchoring.percept import Percept
from anchoring.reacquire import reacquire
from anchoring.track import TrackParams, track, track_many

G = scene_grounding()


def grounded(p, description=None, symbol="x", params=None):
    result = find(symbol, description or the("cup"), [p], G, params)
    assert result.__class__.__name__ == "Anchor"
    return result


@pytest.mark.parametrize("dim", [2, 3])
def test_track_follows_constant_velocity_motion(dim):
    rng = np.random.default_rng(dim)
    velocity = np.array([0.3, -0.2, 0.1])[:dim]
    anchor = grounded(cup("p0", np.zeros(dim)))
    dt = 0.1
    smooth = TrackParams(cycle=CycleParams(accel_std=0.05))  # a steadily moving cup
    for k in range(1, 40):
        truth = velocity * k * dt
        seen = cup(f"p{k}", truth + rng.normal(0, 0.003, dim), k * dt)
        out = track(anchor, [seen], dt, G, smooth)
        assert out.percept_id == f"p{k}"
        anchor = out.anchor
    assert anchor.status is AnchorStatus.TRACKED
    assert anchor.time == pytest.approx(39 * dt)
    np.testing.assert_allclose(anchor.state.velocity, velocity, atol=0.05)
    np.testing.assert_allclose(anchor.position, velocity * 39 * dt, atol=0.01)


def test_without_percept_the_anchor_is_predicted_and_its_covariance_grows():
    anchor = grounded(cup("p0", [0.0, 0.0, 0.0]))
    out = track(anchor, [], 0.5, G)
    assert out.percept_id is None
    assert out.anchor.status is AnchorStatus.PREDICTED
    assert np.trace(out.anchor.state.P) > np.trace(anchor.state.P)
    assert out.anchor.accuracy < anchor.accuracy
    assert out.anchor.time_grounded == 0.0 and out.anchor.time == 0.5


def test_a_percept_outside_the_gate_is_not_used():
    anchor = grounded(cup("p0", [0.0, 0.0, 0.0]))
    out = track(anchor, [cup("far", [1.0, 0.0, 0.0], 0.1)], 0.1, G)
    assert out.percept_id is None and out.anchor.status is AnchorStatus.PREDICTED


def test_a_percept_that_does_not_match_the_description_is_not_used():
    anchor = grounded(cup("p0", [0.0, 0.0, 0.0]))
    box = percept("box", [0.001, 0.0, 0.0], 0.1, shape="suitcase")
    assert track(anchor, [box], 0.1, G).percept_id is None


def test_remembered_attributes_survive_a_percept_that_lacks_them():
    from anchoring_cases import COFFEE

    anchor = grounded(cup("p0", [0.0, 0.0, 0.0], odour=COFFEE), the("cup", "coffee"))
    out = track(anchor, [cup("p1", [0.0, 0.0, 0.0], 0.1)], 0.1, G)
    assert out.percept_id == "p1"
    np.testing.assert_array_equal(out.anchor.signature["odour"], COFFEE)
    assert out.anchor.match.complete  # the description is judged on the signature


def test_percepts_are_assigned_globally_one_per_anchor():
    a1 = grounded(cup("a", [0.0, 0.0, 0.0]), symbol="cup1")
    a2 = grounded(cup("b", [0.03, 0.0, 0.0]), symbol="cup2")
    # p1 is closer to a2 and p2 fits only a1, so greedy would starve a1.
    p1 = cup("p1", [0.02, 0.0, 0.0], 0.1)
    p2 = cup("p2", [-0.02, 0.0, 0.0], 0.1)
    outs = track_many([a1, a2], [p1, p2], 0.1, G)
    assert [o.percept_id for o in outs] == ["p2", "p1"]
    only = track_many([a1, a2], [cup("p3", [0.015, 0.0, 0.0], 0.1)], 0.1, G)
    assert sorted(o.percept_id or "-" for o in only) == ["-", "p3"]


def test_signature_tolerances_prefer_the_percept_that_looks_as_before():
    old = cup("p0", [0.0, 0.0, 0.0], hsv=np.array([0.6, 0.5, 0.5]))
    anchor = grounded(old)
    same = cup("same", [0.004, 0.0, 0.0], 0.1, hsv=np.array([0.6, 0.5, 0.5]))
    other = cup("other", [0.0, 0.0, 0.0], 0.1, hsv=np.array([0.1, 0.5, 0.5]))
    plain = track(anchor, [same, other], 0.1, G)
    assert plain.percept_id == "other"  # closest in space
    params = TrackParams(signature_tolerances={"hsv": 0.1})
    assert track(anchor, [same, other], 0.1, G, params).percept_id == "same"


def test_anchor_without_position_is_matched_on_its_description():
    smell = Percept("s0", "nose", 0.0, {"odour": np.array([1.0, 0.0, 0.0])})
    anchor = grounded(smell, the("coffee"))
    assert anchor.state is None and anchor.accuracy == 0.0
    again = Percept("s1", "nose", 1.0, {"odour": np.array([0.95, 0.05, 0.0])})
    out = track(anchor, [again], 1.0, G)
    assert out.percept_id == "s1" and out.anchor.state is None


def test_anchor_becomes_obsolete_when_unseen_too_long_and_is_then_left_alone():
    anchor = grounded(cup("p0", [0.0, 0.0, 0.0]))
    params = TrackParams(obsolete_after=1.0)
    for _ in range(3):
        anchor = track(anchor, [], 0.4, G, params).anchor
    assert anchor.status is AnchorStatus.OBSOLETE
    after = track(anchor, [cup("p", anchor.position, 1.3)], 0.1, G, params)
    assert after.anchor is anchor and after.percept_id is None


@pytest.mark.parametrize("dt", [-0.1, float("nan"), float("inf")])
def test_bad_dt_is_an_error(dt):
    with pytest.raises(ValueError, match="dt must be"):
        track(grounded(cup("p0", [0, 0, 0])), [], dt, G)


def test_two_d_anchor_with_three_d_percepts_is_an_error():
    anchor = grounded(cup("p0", [0.0, 0.0]))
    with pytest.raises(ValueError, match="2D but percepts are 3D"):
        track(anchor, [cup("p1", [0.0, 0.0, 0.0])], 0.1, G)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"signature_tolerances": {"hsv": 0.0}}, "tolerance"),
        ({"obsolete_after": 0.0}, "obsolete_after"),
        ({"epsilon": 0.0}, "epsilon"),
    ],
)
def test_track_params_checks_fire(kw, message):
    with pytest.raises(ValueError, match=message):
        TrackParams(**kw)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"accel_std": -1.0}, "accel_std"),
        ({"gate_probability": 1.0}, "gate_probability"),
        ({"min_degree": 0.0}, "min_degree"),
        ({"tnorm": "max"}, "t-norm"),
    ],
)
def test_cycle_params_checks_fire(kw, message):
    with pytest.raises(ValueError, match=message):
        CycleParams(**kw)


# Seed 001, Section 4.2: the followed car drives under a bridge while an identical
# car crosses on the bridge exactly where the first would have been.
SPEED = 10.0  # m/s along the lower road (the x axis)
CROSSINGS = [np.array([0.0, 0.0]), np.array([300.0, 0.0])]  # road junctions


def same_road(anchor, p):
    """Cars change road only at crossings."""
    road, was = p.attributes.get("road"), anchor.signature.get("road")
    if road is None or was is None or road == was:
        return None
    if min(np.linalg.norm(anchor.position - c) for c in CROSSINGS) < 15.0:
        return None
    return f"the car is on the {was} road; cars change road only at crossings"


def uav_car(pid, x, y, t, road):
    p = car(pid, [x, y], t)
    return Percept(p.id, p.sensor, t, {**p.attributes, "road": road}, p.covariances)


def follow_car_to_the_bridge():
    first = uav_car("c0", 20.0, 0.0, 2.0, "lower")
    # A car's speed is unknown at first sight but may well be 15 m/s.
    anchor = grounded(first, the("car"), "car1", FindParams(velocity_std=15.0))
    for k in range(3, 10):
        out = track(anchor, [uav_car(f"c{k}", SPEED * k, 0.0, k, "lower")], 1.0, G)
        assert out.percept_id == f"c{k}"
        anchor = out.anchor
    return anchor


def test_uav_look_alike_on_the_bridge_is_vetoed_and_the_anchor_predicted():
    anchor = follow_car_to_the_bridge()
    impostor = uav_car("bridge", 100.0, 0.3, 10.0, "bridge")  # where car1 would be
    fooled = track(anchor, [impostor], 1.0, G)
    assert fooled.percept_id == "bridge"  # without symbolic knowledge
    out = track(anchor, [impostor], 1.0, G, constraints=[same_road])
    assert out.percept_id is None
    assert out.anchor.status is AnchorStatus.PREDICTED
    (veto,) = out.vetoes
    assert veto.symbol == "car1" and veto.percept_id == "bridge"
    assert "change road only at crossings" in veto.reason
    np.testing.assert_allclose(out.anchor.position, [100.0, 0.0], atol=1.0)


def test_uav_car_is_reacquired_at_the_far_end_of_the_bridge():
    anchor = follow_car_to_the_bridge()
    lost = track(
        anchor,
        [uav_car("bridge", 100.0, 0.3, 10.0, "bridge")],
        1.0,
        G,
        constraints=[same_road],
    ).anchor
    far_end = np.array([112.0, 0.0])

    def reappears_at_far_end(a, elapsed):
        return far_end, np.diag([9.0, 1.0])

    seen = [
        uav_car("bridge", 100.0, 12.0, 11.5, "bridge"),
        uav_car("back", 114.0, 0.2, 11.5, "lower"),
    ]
    out = reacquire(
        lost, seen, 1.5, G, hook=reappears_at_far_end, constraints=[same_road]
    )
    assert out.percept_id == "back"
    assert out.anchor.status is AnchorStatus.GROUNDED
    assert out.anchor.time_grounded == pytest.approx(11.5)


@pytest.mark.parametrize("seed", range(4))
def test_tracked_match_equals_matching_the_merged_signature(seed):
    from anchoring_cases import CHOCOLATE, COFFEE

    from anchoring.matching import match

    rng = np.random.default_rng(seed)
    description = the("cup", "coffee", "small")
    anchor = grounded(cup("p0", [0.0, 0.0, 0.0]), description)
    for k in range(1, 8):
        extra = {}
        if rng.random() < 0.5:
            extra["odour"] = COFFEE if rng.random() < 0.5 else CHOCOLATE
        if rng.random() < 0.5:
            extra["size"] = np.array([rng.uniform(0.0, 0.8), 0.1, 0.1])
        p = percept(f"p{k}", [0.0, 0.0, 0.0], 0.1 * k, shape="cup", **extra)
        anchor = track(anchor, [p], 0.1, G).anchor
        expected = match(description, anchor.signature, G)
        assert anchor.match == expected
