import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.kalman import (
    constant_velocity,
    gate_threshold,
    initial_state,
    inverse_spd,
    mahalanobis2,
    position_observation,
    predict,
    update,
)


def is_symmetric_psd(P, tol=1e-9):
    scale = max(1.0, float(np.abs(P).max()))
    return np.allclose(P, np.swapaxes(P, -1, -2), atol=tol * scale) and (
        np.linalg.eigvalsh(P).min() >= -tol * scale
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_constant_velocity_moves_position_by_velocity(dim):
    F, Q = constant_velocity(dim, 0.5, 1.0)
    x = np.concatenate([np.zeros(dim), np.ones(dim)])
    np.testing.assert_allclose((F @ x)[:dim], 0.5)
    assert F.shape == Q.shape == (2 * dim, 2 * dim)
    assert is_symmetric_psd(Q)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((4, 0.1, 1.0), "2 or 3"),
        ((2, -0.1, 1.0), "dt"),
        ((2, np.nan, 1.0), "dt"),
        ((2, 0.1, -1.0), "accel_std"),
    ],
)
def test_constant_velocity_rejects_bad_arguments(args, message):
    with pytest.raises(ValueError, match=message):
        constant_velocity(*args)


def test_zero_dt_prediction_changes_nothing():
    x, P = initial_state(np.array([1.0, 2.0]), np.eye(2) * 0.01, 1.0)
    F, Q = constant_velocity(2, 0.0, 3.0)
    x2, P2 = predict(x, P, F, Q)
    np.testing.assert_array_equal(x, x2)
    np.testing.assert_allclose(P, P2)


def test_update_pulls_towards_measurement_and_shrinks_covariance():
    x, P = initial_state(np.array([0.0, 0.0, 0.0]), np.eye(3), 1.0)
    out = update(x, P, np.array([1.0, 0.0, 0.0]), np.eye(3), position_observation(3))
    np.testing.assert_allclose(out.x[:3], [0.5, 0.0, 0.0])
    assert np.trace(out.P[:3, :3]) < np.trace(P[:3, :3])
    assert out.d2 == pytest.approx(0.5)


def test_batched_update_equals_one_by_one():
    rng = np.random.default_rng(1)
    H = position_observation(2)
    xs, Ps, zs, Rs = [], [], [], []
    for _ in range(5):
        A = rng.normal(size=(4, 4))
        xs.append(rng.normal(size=4))
        Ps.append(A @ A.T + np.eye(4) * 0.1)
        zs.append(rng.normal(size=2))
        B = rng.normal(size=(2, 2))
        Rs.append(B @ B.T + np.eye(2) * 0.1)
    batch = update(np.stack(xs), np.stack(Ps), np.stack(zs), np.stack(Rs), H)
    for i in range(5):
        one = update(xs[i], Ps[i], zs[i], Rs[i], H)
        np.testing.assert_allclose(batch.x[i], one.x)
        np.testing.assert_allclose(batch.P[i], one.P)
        assert batch.d2[i] == pytest.approx(float(one.d2))


@pytest.mark.parametrize("m", [1, 2, 3, 4])
def test_inverse_spd_matches_lapack(m):
    rng = np.random.default_rng(m)
    A = rng.normal(size=(7, m, m))
    S = A @ np.swapaxes(A, -1, -2) + np.eye(m)
    np.testing.assert_allclose(inverse_spd(S), np.linalg.inv(S), rtol=1e-9, atol=1e-12)
    y = rng.normal(size=(7, m))
    expected = np.einsum("ki,kij,kj->k", y, np.linalg.inv(S), y)
    np.testing.assert_allclose(mahalanobis2(y, S), expected)


def test_gate_threshold_is_a_chi2_quantile():
    assert gate_threshold(0.95, 2) == pytest.approx(5.991, abs=1e-3)
    with pytest.raises(ValueError, match="gate probability"):
        gate_threshold(1.0, 2)


def test_initial_state_checks_its_inputs():
    with pytest.raises(ValueError, match="2D or 3D"):
        initial_state(np.zeros(4), np.eye(4), 1.0)
    with pytest.raises(ValueError, match="not symmetric"):
        initial_state(np.zeros(2), [[1.0, 0.5], [0.0, 1.0]], 1.0)
    with pytest.raises(ValueError, match="velocity_std"):
        initial_state(np.zeros(2), np.eye(2), 0.0)


step = st.one_of(
    st.tuples(st.just("predict"), st.floats(0.0, 5.0), st.floats(0.0, 3.0)),
    st.tuples(
        st.just("update"),
        st.floats(-100, 100),
        st.floats(1e-4, 1e2),
    ),
)


@settings(max_examples=80, deadline=None)
@given(
    dim=st.sampled_from([2, 3]),
    steps=st.lists(step, min_size=1, max_size=25),
    std=st.floats(1e-3, 10.0),
)
def test_covariance_stays_symmetric_psd_through_any_sequence(dim, steps, std):
    x, P = initial_state(np.zeros(dim), np.eye(dim) * std**2, 1.0)
    H = position_observation(dim)
    for kind, a, b in steps:
        if kind == "predict":
            x, P = predict(x, P, *constant_velocity(dim, a, b))
        else:
            out = update(x, P, np.full(dim, a), np.eye(dim) * b, H)
            x, P = out.x, out.P
        assert np.all(np.isfinite(x))
        assert is_symmetric_psd(P)


def test_position_update_with_the_gates_inverse_equals_the_generic_update():
    from anchoring.kalman import inverse_spd, update_position

    rng = np.random.default_rng(7)
    A = rng.normal(size=(4, 6, 6))
    P = A @ np.swapaxes(A, -1, -2) + np.eye(6)
    x, z = rng.normal(size=(4, 6)), rng.normal(size=(4, 3))
    R = np.tile(np.eye(3) * 0.1, (4, 1, 1))
    generic = update(x, P, z, R, position_observation(3))
    for S_inv in (None, inverse_spd(P[:, :3, :3] + R)):
        fast = update_position(x, P, z, R, S_inv)
        np.testing.assert_allclose(fast.x, generic.x)
        np.testing.assert_allclose(fast.P, generic.P)
        np.testing.assert_allclose(fast.d2, generic.d2)


def random_covariances(rng, count, n, rank=None):
    A = rng.normal(size=(count, n, rank or n)) * rng.uniform(1e-3, 10.0, (count, 1, 1))
    return (
        A @ np.swapaxes(A, -1, -2) + np.swapaxes(A @ np.swapaxes(A, -1, -2), -1, -2)
    ) / 2


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 40),
    dim=st.sampled_from([2, 3]),
    dt=st.floats(0.0, 3.0),
    accel=st.floats(0.0, 5.0),
)
def test_stacked_prediction_equals_one_state_at_a_time(seed, count, dim, dt, accel):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(count, 2 * dim))
    P = random_covariances(rng, count, 2 * dim)
    F, Q = constant_velocity(dim, dt, accel)
    xs, Ps = predict(x, P, F, Q)  # the one-product path for a stack with one F
    for i in range(count):
        x1, P1 = predict(x[i], P[i], F, Q)  # the generic path, one state
        scale = max(1.0, float(np.abs(P1).max()))
        np.testing.assert_allclose(xs[i], x1, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(Ps[i], P1, rtol=1e-12, atol=1e-12 * scale)
    assert np.array_equal(Ps, np.swapaxes(Ps, -1, -2))


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 40),
    dim=st.sampled_from([2, 3]),
)
def test_batched_joseph_update_equals_the_generic_update(seed, count, dim):
    from anchoring.kalman import correct_position

    rng = np.random.default_rng(seed)
    x = rng.normal(size=(count, 2 * dim))
    P = random_covariances(rng, count, 2 * dim, rank=rng.integers(1, 2 * dim + 1))
    z = rng.normal(size=(count, dim))
    R = random_covariances(rng, count, dim) + np.eye(dim) * 1e-4
    S_inv = inverse_spd(P[:, :dim, :dim] + R)
    xs, Ps = correct_position(x, P, z, R, S_inv)
    H = position_observation(dim)
    for i in range(count):
        one = update(x[i], P[i], z[i], R[i], H)
        scale = max(1.0, float(np.abs(P[i]).max()))
        np.testing.assert_allclose(xs[i], one.x, rtol=1e-7, atol=1e-9 * scale)
        np.testing.assert_allclose(Ps[i], one.P, rtol=1e-7, atol=1e-9 * scale)
        assert is_symmetric_psd(Ps[i], tol=1e-7)
