"""SE(2)/SE(3) pose maths: Jacobians, inverses, propagation, PoseEstimate."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring import poses, poses_se3
from anchoring.poses import (
    GROUPS,
    PoseEstimate,
    Space,
    check_covariance,
    propagate,
    se2_compose,
    se2_difference,
    se2_inverse,
    se2_relative,
    space_of,
    wrap_angle,
)
from anchoring.poses_se3 import (
    se3_compose,
    se3_difference,
    se3_exp,
    se3_inverse,
    se3_log,
    se3_relative,
)

coord = st.floats(-5.0, 5.0, allow_nan=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)
se2 = st.tuples(coord, coord, angle).map(np.array)
small = st.floats(-1.0, 1.0, allow_nan=False)
tangent6 = st.tuples(coord, coord, coord, small, small, small).map(np.array)


def random_cov(rng: np.random.Generator, dim: int, scale: float = 1e-3) -> np.ndarray:
    root = rng.normal(size=(dim, dim)) * np.sqrt(scale)
    return root @ root.T + scale * 0.1 * np.eye(dim)


def numeric_jacobian(f, x: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences of an SE(2) function, with the angle output wrapped."""
    cols = []
    for i in range(x.size):
        dx = np.zeros_like(x)
        dx[i] = step
        cols.append(se2_difference(f(x - dx), f(x + dx)) / (2 * step))
    return np.stack(cols, -1)


def numeric_jacobian_se3(f, t: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences on left perturbations of an SE(3) function."""
    cols = []
    for i in range(6):
        xi = np.zeros(6)
        xi[i] = step
        plus, minus = f(se3_exp(xi) @ t), f(se3_exp(-xi) @ t)
        cols.append(se3_difference(minus, plus) / (2 * step))
    return np.stack(cols, -1)


@pytest.mark.parametrize("module", [poses, poses_se3])
def test_doctests_pass(module) -> None:
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


@given(st.floats(-100.0, 100.0, allow_nan=False))
def test_wrap_angle_stays_in_half_open_interval(theta: float) -> None:
    wrapped = float(wrap_angle(theta))
    assert -np.pi < wrapped <= np.pi
    assert np.isclose(np.sin(wrapped), np.sin(theta), atol=1e-9)
    assert np.isclose(np.cos(wrapped), np.cos(theta), atol=1e-9)


@given(se2, se2)
def test_se2_jacobians_match_finite_differences(a: np.ndarray, b: np.ndarray) -> None:
    close = np.testing.assert_allclose
    _, ja, jb = se2_compose(a, b)
    close(ja, numeric_jacobian(lambda x: se2_compose(x, b)[0], a), atol=1e-5)
    close(jb, numeric_jacobian(lambda x: se2_compose(a, x)[0], b), atol=1e-5)
    _, ra, rb = se2_relative(a, b)
    close(ra, numeric_jacobian(lambda x: se2_relative(x, b)[0], a), atol=1e-5)
    close(rb, numeric_jacobian(lambda x: se2_relative(a, x)[0], b), atol=1e-5)
    _, ji = se2_inverse(a)
    close(ji, numeric_jacobian(lambda x: se2_inverse(x)[0], a), atol=1e-5)


@given(se2, se2)
def test_se2_relative_is_inverse_then_compose(a: np.ndarray, b: np.ndarray) -> None:
    rel, _, _ = se2_relative(a, b)
    inv, _ = se2_inverse(a)
    assert np.allclose(se2_difference(se2_compose(inv, b)[0], rel), 0.0, atol=1e-9)
    assert np.allclose(se2_difference(se2_compose(a, rel)[0], b), 0.0, atol=1e-9)


@settings(max_examples=40)
@given(se2, st.integers(0, 2**32 - 1))
def test_relation_composed_with_its_inverse_is_identity_with_zero_mean_error(
    r: np.ndarray, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    cov = random_cov(rng, 3)
    inv, j_inv = se2_inverse(r)
    ident, ja, jb = se2_compose(r, inv)
    assert np.allclose(ident, 0.0, atol=1e-9)
    # The same relation on both sides: the error terms cancel, Σ = (Ja + Jb J⊖) Σ (·)ᵀ.
    joint = ja + jb @ j_inv
    assert np.allclose(propagate([joint], [cov]), 0.0, atol=1e-12)
    samples = rng.multivariate_normal(r, cov, size=200)
    errors, _, _ = se2_compose(samples, se2_inverse(samples)[0])
    assert np.allclose(errors, 0.0, atol=1e-9)
    # The inverse's covariance stays symmetric positive semi-definite.
    inv_cov = propagate([j_inv], [cov])
    assert np.allclose(inv_cov, inv_cov.T)
    assert np.linalg.eigvalsh(inv_cov).min() >= -1e-12


@settings(max_examples=30)
@given(st.integers(0, 2**32 - 1), st.integers(1, 4))
def test_propagation_keeps_covariances_symmetric_psd(seed: int, k: int) -> None:
    rng = np.random.default_rng(seed)
    jacs = [rng.normal(size=(3, 3)) for _ in range(k)]
    covs = [random_cov(rng, 3) for _ in range(k)]
    out = propagate(jacs, covs)
    assert np.array_equal(out, out.T)
    assert np.linalg.eigvalsh(out).min() >= -1e-12 * np.abs(out).max()


@pytest.mark.parametrize("space", list(Space))
def test_analytic_propagation_matches_sampling(space: Space) -> None:
    """First-order compose covariance against a Monte Carlo reference."""
    rng = np.random.default_rng(7)
    group = GROUPS[space]
    if space is Space.SE2:
        a, b = np.array([0.6, -0.8, np.pi / 2]), np.array([0.6, -1.0, -1.48])
    else:
        a = se3_exp(np.array([0.6, -0.8, 0.2, 0.1, 0.2, 1.5]))
        b = se3_exp(np.array([0.5, 0.7, -0.1, -0.3, 0.1, 0.4]))
    cov_a, cov_b = random_cov(rng, group.dim, 1e-4), random_cov(rng, group.dim, 1e-4)
    c, ja, jb = group.compose(a, b)
    analytic = propagate([ja, jb], [cov_a, cov_b])
    n = 20000
    da = rng.multivariate_normal(np.zeros(group.dim), cov_a, size=n)
    db = rng.multivariate_normal(np.zeros(group.dim), cov_b, size=n)
    a_s = group.retract(np.broadcast_to(a, (n, *np.shape(a))).copy(), da)
    b_s = group.retract(np.broadcast_to(b, (n, *np.shape(b))).copy(), db)
    c_s = np.broadcast_to(c, a_s.shape).copy()
    err = group.difference(c_s, group.compose(a_s, b_s)[0])
    sampled = np.cov(err.T)
    bound = 4 * np.sqrt(np.diag(analytic).max() / n) + 1e-4
    assert np.allclose(err.mean(0), 0.0, atol=bound)
    assert np.allclose(sampled, analytic, atol=0.05 * np.abs(analytic).max())


@settings(max_examples=30)
@given(tangent6, tangent6)
def test_se3_jacobians_match_finite_differences(xa: np.ndarray, xb: np.ndarray) -> None:
    close = np.testing.assert_allclose
    a, b = se3_exp(xa), se3_exp(xb)
    _, ja, jb = se3_compose(a, b)
    close(ja, numeric_jacobian_se3(lambda t: t @ b, a), atol=1e-4)
    close(jb, numeric_jacobian_se3(lambda t: a @ t, b), atol=1e-4)
    _, ji = se3_inverse(a)
    close(ji, numeric_jacobian_se3(lambda t: se3_inverse(t)[0], a), atol=1e-4)
    _, ra, rb = se3_relative(a, b)
    close(ra, numeric_jacobian_se3(lambda t: se3_relative(t, b)[0], a), atol=1e-4)
    close(rb, numeric_jacobian_se3(lambda t: se3_relative(a, t)[0], b), atol=1e-4)


@given(tangent6)
def test_se3_exp_log_round_trip(xi: np.ndarray) -> None:
    t = se3_exp(xi)
    assert np.allclose(t[:3, :3].T @ t[:3, :3], np.eye(3), atol=1e-9)
    assert np.allclose(se3_log(t), xi, atol=1e-7)
    inv, _ = se3_inverse(t)
    assert np.allclose(se3_compose(t, inv)[0], np.eye(4), atol=1e-9)


def test_space_of_refuses_other_shapes() -> None:
    assert space_of(np.eye(4)) is Space.SE3
    with pytest.raises(ValueError, match="shape"):
        space_of(np.zeros(2))


def test_propagate_needs_matching_lists() -> None:
    with pytest.raises(ValueError, match="one covariance per Jacobian"):
        propagate([np.eye(3)], [])


@pytest.mark.parametrize(
    ("cov", "message"),
    [
        (np.eye(2), "shape"),
        (np.diag([1.0, np.nan, 1.0]), "non-finite"),
        (np.array([[1.0, 0.5, 0], [0, 1.0, 0], [0, 0, 1.0]]), "not symmetric"),
        (np.diag([1.0, 0.0, 1.0]), "not positive definite"),
        (np.diag([1.0, -1.0, 1.0]), "not positive definite"),
    ],
)
def test_check_covariance_refuses_bad_matrices(cov: np.ndarray, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        check_covariance(cov, 3)


def test_pose_estimate_normalises_and_freezes() -> None:
    est = PoseEstimate("cart", np.array([1.0, 2.0, 3 * np.pi / 2]), np.eye(3), epoch=1)
    assert est.space is Space.SE2
    assert np.isclose(est.mean[2], -np.pi / 2)
    with pytest.raises(ValueError):
        est.mean[0] = 5.0
    with pytest.raises(AttributeError):
        est.symbol = "other"  # type: ignore[misc]


bad_rotation = np.eye(4)
bad_rotation[0, 0] = 2.0
bad_last_row = np.eye(4)
bad_last_row[3, 0] = 1.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"symbol": ""}, "symbol"),
        ({"mean": np.zeros(4)}, "shape"),
        ({"mean": np.array([0.0, np.inf, 0.0])}, "non-finite"),
        ({"mean": bad_rotation, "cov": np.eye(6)}, "SO\\(3\\)"),
        ({"mean": bad_last_row, "cov": np.eye(6)}, "last row"),
        ({"cov": np.eye(6)}, "shape"),
        ({"cov": np.diag([1.0, 1.0, 0.0])}, "positive definite"),
        ({"epoch": -1}, "epoch"),
        ({"epoch": 1.5}, "epoch"),
        ({"epoch": True}, "epoch"),
        ({"time": float("nan")}, "time"),
        ({"source": "guessed"}, "source"),
    ],
)
def test_pose_estimate_checks_fire(kwargs: dict, message: str) -> None:
    args = {"symbol": "cart", "mean": np.zeros(3), "cov": np.eye(3), "epoch": 0}
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        PoseEstimate(**args)


@settings(max_examples=40)
@given(st.lists(se2, min_size=1, max_size=6), st.integers(0, 2**32 - 1))
def test_compose_gaussian_equals_jacobian_propagation(poses, seed: int) -> None:
    rng = np.random.default_rng(seed)
    a = np.array(poses)
    b = np.roll(a, 1, axis=0)
    cov_a = np.stack([random_cov(rng, 3) for _ in poses])
    cov_b = np.stack([random_cov(rng, 3) for _ in poses])
    c, cov = GROUPS[Space.SE2].compose_gaussian(a, cov_a, b, cov_b)
    ref, ja, jb = se2_compose(a, b)
    np.testing.assert_allclose(c, ref, atol=1e-12)
    np.testing.assert_allclose(cov, propagate([ja, jb], [cov_a, cov_b]), atol=1e-12)
