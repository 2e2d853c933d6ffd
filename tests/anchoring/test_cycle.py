import numpy as np
import pytest
from anchoring_cases import scene_grounding
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.cycle import CycleParams, candidate_pairs, run_cycle
from anchoring.description import the
from anchoring.percept import Percept
from anchoring.table import PerceptTable

G = scene_grounding()
PARAMS = CycleParams()


def one_anchor(dim=3):
    x = np.zeros((1, 2 * dim))
    P = np.eye(2 * dim)[None] * 1e-3
    return x, P, np.array([True])


def cup_at(pid, position, size=0.1):
    pos = np.asarray(position, dtype=float)
    return Percept(
        pid,
        "camera",
        0.0,
        {"position": pos, "shape": "cup", "size": np.array([size, 0.1, 0.1])},
        {"position": np.eye(pos.size) * 1e-4},
    )


@settings(max_examples=50, deadline=None)
@given(
    offset=st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3),
    size=st.floats(0.0, 1.0),
)
def test_a_perfect_percept_scores_at_least_as_high_as_a_perturbed_one(offset, size):
    x, P, has = one_anchor()
    description = [the("cup", "small")]
    perfect = PerceptTable.from_percepts([cup_at("p", [0.0, 0.0, 0.0])])
    perturbed = PerceptTable.from_percepts([cup_at("q", offset, size)])
    best = run_cycle(x, P, has, description, perfect, 0.0, G, PARAMS)
    other = run_cycle(x, P, has, description, perturbed, 0.0, G, PARAMS)
    assert best.assigned[0] == 0 and best.score[0] == pytest.approx(1.0)
    assert best.score[0] >= other.score[0]
    assert 0.0 <= other.score[0] <= 1.0


def test_prediction_only_rows_keep_the_predicted_state():
    x, P, has = one_anchor()
    table = PerceptTable.from_percepts([cup_at("far", [5.0, 0.0, 0.0])])
    out = run_cycle(x, P, has, [the("cup")], table, 0.5, G, PARAMS)
    assert out.assigned.tolist() == [-1] and np.isnan(out.d2[0])
    np.testing.assert_array_equal(out.x, out.predicted_x)
    np.testing.assert_array_equal(out.P, out.predicted_P)


def test_anchor_without_state_pairs_with_every_percept():
    x, P, _ = one_anchor()
    table = PerceptTable.from_percepts([cup_at("a", [0, 0, 0]), cup_at("b", [9, 9, 9])])
    pairs = candidate_pairs(x, P, np.array([False]), table, 9.0)
    assert pairs.cols.tolist() == [0, 1] and pairs.d2.tolist() == [0.0, 0.0]


def test_shapes_are_checked():
    x, P, has = one_anchor()
    table = PerceptTable.from_percepts([cup_at("a", [0, 0, 0])])
    with pytest.raises(ValueError, match="need 2 states"):
        run_cycle(x, P, has, [the("cup"), the("cup")], table, 0.1, G, PARAMS)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 30), dt=st.floats(0.0, 0.3))
def test_the_vectorised_cycle_equals_the_scalar_filter_and_match(seed, n, dt):
    from anchoring.bench import bench_grounding, make_scene
    from anchoring.kalman import (
        constant_velocity,
        position_observation,
        predict,
        update,
    )
    from anchoring.matching import match
    from anchoring.track import stack_states

    scene = make_scene(n, np.random.default_rng(seed), dt=0.1)
    g = bench_grounding()
    x, P, has = stack_states(scene.anchors)
    table = PerceptTable.from_percepts(scene.percepts)
    descriptions = [anchor.description for anchor in scene.anchors]
    out = run_cycle(x, P, has, descriptions, table, dt, g, PARAMS)
    F, Q = constant_velocity(3, dt, PARAMS.accel_std)
    H = position_observation(3)
    for i, col in enumerate(out.assigned.tolist()):
        xp, Pp = predict(x[i], P[i], F, Q)  # one state, the generic products
        np.testing.assert_allclose(out.predicted_x[i], xp, atol=1e-12)
        np.testing.assert_allclose(out.predicted_P[i], Pp, atol=1e-12)
        if col < 0:
            np.testing.assert_array_equal(out.x[i], out.predicted_x[i])
            continue
        p = scene.percepts[col]
        one = update(xp, Pp, p.position(), p.covariances["position"], H)
        np.testing.assert_allclose(out.x[i], one.x, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(out.P[i], one.P, rtol=1e-9, atol=1e-12)
        assert out.d2[i] == pytest.approx(float(one.d2), rel=1e-9)
        possibility = match(descriptions[i], p.attributes, g).possibility
        expected = min(possibility, float(np.exp(-0.5 * one.d2)))
        assert out.score[i] == pytest.approx(expected, rel=1e-9, abs=1e-12)
