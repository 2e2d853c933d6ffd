import numpy as np
import pytest
from anchoring_cases import cup, scene_grounding

from anchoring.anchor import AnchorStatus
from anchoring.cycle import CycleParams
from anchoring.description import the
from anchoring.find import FindParams, find
from anchoring.manager import Anchoring
from anchoring.reacquire import ReacquireParams, predict_lost, reacquire
from anchoring.track import TrackParams, track

G = scene_grounding()
BLUE, RED = np.array([0.6, 0.8, 0.6]), np.array([0.0, 0.8, 0.6])


def put_down_cup(position=(0.5, 0.0, 0.8), hsv=BLUE, symbol="cup-22"):
    anchor = find(symbol, the("cup"), [cup("p0", position, hsv=hsv)], G)
    return track(anchor, [], 1.0, G).anchor  # then the robot looked elsewhere


@pytest.mark.parametrize("elapsed", [1.0, 10.0, 60.0])
def test_prediction_covariance_grows_with_elapsed_time(elapsed):
    anchor = put_down_cup()
    params = ReacquireParams().track
    _, P_short, _ = predict_lost([anchor], 0.5, params)
    _, P_long, _ = predict_lost([anchor], elapsed, params)
    assert np.trace(P_long[0]) > np.trace(P_short[0]) > np.trace(anchor.state.P)


def test_reacquire_uses_the_remembered_signature_not_just_the_description():
    # Seed 001, Section 3.3: PutDown(cup-22), attend elsewhere, PickUp(cup-22).
    anchor = put_down_cup()
    params = ReacquireParams(signature_tolerances={"hsv": 0.1})
    red_cup = cup("red", [0.52, 0.0, 0.8], 30.0, hsv=RED)
    blue_cup = cup("blue", [0.6, 0.05, 0.8], 30.0, hsv=BLUE)
    out = reacquire(anchor, [red_cup, blue_cup], 29.0, G, params)
    assert out.percept_id == "blue"
    assert out.anchor.status is AnchorStatus.GROUNDED
    assert reacquire(anchor, [red_cup, blue_cup], 29.0, G).percept_id == "blue"
    blind = ReacquireParams(signature_tolerances={})  # the position alone decides
    assert reacquire(anchor, [red_cup, blue_cup], 29.0, G, blind).percept_id == "red"
    # Find alone cannot tell them apart: both are "the cup".
    assert find("cup-22", the("cup"), [red_cup, blue_cup], G).__class__.__name__ == (
        "Ambiguous"
    )


def test_reacquire_without_a_match_keeps_the_grown_prediction():
    anchor = put_down_cup()
    out = reacquire(anchor, [], 5.0, G)
    assert out.percept_id is None
    assert out.anchor.status is AnchorStatus.PREDICTED
    assert np.trace(out.anchor.state.P) > np.trace(anchor.state.P)
    short = ReacquireParams(track=TrackParams(obsolete_after=2.0))
    assert reacquire(anchor, [], 5.0, G, short).anchor.status is AnchorStatus.OBSOLETE


def test_reacquire_revives_an_obsolete_anchor():
    anchor = put_down_cup().evolve(status=AnchorStatus.OBSOLETE)
    out = reacquire(anchor, [cup("p", [0.5, 0.0, 0.8], 4.0, hsv=BLUE)], 3.0, G)
    assert out.percept_id == "p" and out.anchor.status is AnchorStatus.GROUNDED


def test_symbolic_prediction_hook_moves_the_expected_position():
    still = FindParams(velocity_std=0.05)  # a cup put down on a table stays there
    anchor = find("cup-22", the("cup"), [cup("p0", [0.5, 0.0, 0.8])], G, still)
    params = ReacquireParams(track=TrackParams(cycle=CycleParams(accel_std=0.05)))
    moved = cup("moved", [5.0, 4.0, 0.8], 10.0, hsv=BLUE)  # someone carried it away
    assert reacquire(anchor, [moved], 9.0, G, params).percept_id is None

    def carried_to_the_shelf(a, elapsed):
        assert a.symbol == "cup-22" and elapsed == 9.0
        return np.array([5.0, 4.0, 0.8]), np.eye(3) * 0.01

    out = reacquire(anchor, [moved], 9.0, G, params, hook=carried_to_the_shelf)
    assert out.percept_id == "moved"


@pytest.mark.parametrize(
    ("guess", "message"),
    [
        ((np.zeros(2), np.eye(2)), "finite 3-vector"),
        ((np.array([np.nan, 0, 0]), np.eye(3)), "finite 3-vector"),
        ((np.zeros(3), -np.eye(3)), "not positive definite"),
        (
            (np.zeros(3), np.ones((3, 3)) + np.diag([0, 0, 1e-3]) * 0),
            "positive definite",
        ),
    ],
)
def test_bad_hook_results_are_errors_naming_the_anchor(guess, message):
    anchor = put_down_cup()
    with pytest.raises(ValueError, match=message):
        reacquire(anchor, [], 1.0, G, hook=lambda a, e: guess)


def test_negative_elapsed_is_an_error():
    with pytest.raises(ValueError, match="dt must be"):
        reacquire(put_down_cup(), [], -1.0, G)


def test_reacquire_updates_the_best_scoring_anchor_in_the_full_anchor_list():
    # The best index among the lost anchors is mapped back to the anchor it
    # belongs to, not used to index the full list of anchors.
    manager = Anchoring(
        G, reacquire_params=ReacquireParams(signature_tolerances={"hsv": 0.1})
    )
    seen = [
        cup("p0", [0.0, 0.0, 0.8], hsv=RED),
        cup("p1", [1.0, 0.0, 0.8], hsv=BLUE),
        cup("p2", [2.0, 0.0, 0.8], hsv=BLUE),
    ]
    for i, p in enumerate(seen):
        found = manager.find(f"cup{i}", the("cup"), [p])
        assert found.percept.id == p.id
    # cup0 and cup1 stay in view; cup2 is lost.
    still = [
        cup("q0", [0.0, 0.0, 0.8], 1.0, hsv=RED),
        cup("q1", [1.0, 0.0, 0.8], 1.0, hsv=BLUE),
    ]
    manager.track_all(still, 1.0)
    assert manager["cup2"].status is AnchorStatus.PREDICTED
    back = cup("r", [2.05, 0.0, 0.8], 3.0, hsv=BLUE)
    outcomes = manager.reacquire([back], 2.0)
    assert set(outcomes) == {"cup2"}
    assert outcomes["cup2"].percept_id == "r"
    assert manager["cup2"].percept.id == "r"
    assert manager["cup2"].status is AnchorStatus.GROUNDED
    assert manager["cup0"].percept.id == "q0" and manager["cup1"].percept.id == "q1"
    # Reacquiring named symbols in any order gives each its own best percept.
    outcomes = manager.reacquire(
        [
            cup("s1", [1.0, 0.0, 0.8], 5.0, hsv=BLUE),
            cup("s0", [0.0, 0.0, 0.8], 5.0, hsv=RED),
        ],
        2.0,
        symbols=["cup1", "cup0"],
    )
    assert outcomes["cup0"].percept_id == "s0" and outcomes["cup1"].percept_id == "s1"
