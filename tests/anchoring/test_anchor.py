import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import erf

from anchoring.anchor import (
    Anchor,
    AnchorStatus,
    AnchorTimeline,
    SpatialState,
    check_covariances,
    position_accuracy,
)
from anchoring.description import the


def state(dim=2, var=1e-4):
    return SpatialState(np.zeros(2 * dim), np.eye(2 * dim) * var)


def anchor(t=0.0, status=AnchorStatus.TRACKED, symbol="cup-22", **kw):
    fields = dict(
        symbol=symbol,
        description=the("cup"),
        percept=None,
        signature={"shape": "cup"},
        state=state(),
        time=t,
        time_grounded=t,
        status=status,
    )
    fields.update(kw)
    return Anchor(**fields)


@pytest.mark.parametrize("sigmas", [(0.01, 0.01), (0.005, 0.02, 0.01), (0.1,)])
def test_accuracy_is_the_per_axis_probability_of_eq_1(sigmas):
    eps = 0.01
    expected = math.prod(erf(eps / (s * math.sqrt(2))) for s in sigmas)
    assert position_accuracy(np.diag(np.square(sigmas)), eps) == pytest.approx(expected)


def test_accuracy_decreases_as_variance_grows_and_epsilon_is_checked():
    values = [position_accuracy(np.eye(2) * v) for v in (1e-6, 1e-4, 1e-2, 1.0)]
    assert values == sorted(values, reverse=True)
    assert 0.0 <= values[-1] < values[0] <= 1.0
    with pytest.raises(ValueError, match="epsilon"):
        position_accuracy(np.eye(2), 0.0)


def test_anchor_mirrors_position_into_signature_and_computes_accuracy():
    a = anchor().evolve()
    np.testing.assert_array_equal(a.signature["position"], [0.0, 0.0])
    assert a.accuracy == pytest.approx(position_accuracy(np.eye(2) * 1e-4))
    assert anchor(state=None).evolve().accuracy == 0.0


@pytest.mark.parametrize(
    ("x", "P", "message"),
    [
        (np.zeros(3), np.eye(3), "2D/3D"),
        (np.zeros(4), np.eye(3), "4x4"),
        (np.zeros(4), np.eye(4) * np.nan, "NaN"),
        (np.zeros(4), np.triu(np.ones((4, 4))), "not symmetric"),
        (np.zeros(4), -np.eye(4), "positive semi-definite"),
    ],
)
def test_spatial_state_checks_fire(x, P, message):
    with pytest.raises(ValueError, match=message):
        SpatialState(x, P)


@pytest.mark.parametrize(
    ("kw", "error", "message"),
    [
        ({"symbol": ""}, ValueError, "symbol"),
        ({"status": "tracked"}, TypeError, "AnchorStatus"),
        ({"time": math.inf}, ValueError, "finite"),
        ({"time_grounded": 5.0}, ValueError, "grounded at 5.0"),
        ({"accuracy": 1.5}, ValueError, "accuracy"),
    ],
)
def test_anchor_checks_fire(kw, error, message):
    with pytest.raises(error, match=message):
        anchor(**kw)


def test_timeline_is_a_partial_function_of_time():
    timeline = AnchorTimeline("cup-22")
    assert timeline.at(0.0) is None and timeline.latest is None
    first, second = anchor(1.0), anchor(2.0, AnchorStatus.PREDICTED, time_grounded=1.0)
    gone = anchor(3.0, AnchorStatus.OBSOLETE, time_grounded=1.0)
    for value in (first, second, gone):
        timeline.append(value)
    assert timeline.at(0.5) is None  # before it was grounded
    assert timeline.at(1.0) is first and timeline.at(1.9) is first
    assert timeline.at(2.5) is second
    assert timeline.at(10.0) is None  # obsolete: undefined
    assert timeline.latest is gone and len(timeline) == 3 and list(timeline)[0] is first


def test_timeline_refuses_other_symbols_and_going_back_in_time():
    timeline = AnchorTimeline("cup-22")
    timeline.append(anchor(2.0))
    with pytest.raises(ValueError, match="before"):
        timeline.append(anchor(1.0))
    with pytest.raises(ValueError, match="cannot hold"):
        timeline.append(anchor(3.0, symbol="cup-23"))


def eigen_reference(P):
    """The PSD rule of check_covariances, decided by the eigenvalues."""
    scale = np.maximum(1.0, np.abs(P).max(axis=(-2, -1)))
    return np.linalg.eigvalsh(P)[..., 0] < -1e-9 * scale


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    count=st.integers(1, 30),
    n=st.sampled_from([2, 4, 6]),
    shift=st.sampled_from([0.0, 1e-6, -1e-6, -1e-3, -1.0]),
)
def test_covariance_check_agrees_with_the_eigenvalues(seed, count, n, shift):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(count, n, n - 1))  # rank n - 1: PSD with a zero eigenvalue
    P = A @ np.swapaxes(A, -1, -2)
    P = (P + np.swapaxes(P, -1, -2)) / 2
    bad = rng.random(count) < 0.3
    P[bad] += shift * np.eye(n)  # some matrices pushed below (or above) zero
    expected = eigen_reference(P)
    if expected.any():
        first = int(np.flatnonzero(expected)[0])
        with pytest.raises(ValueError, match=f"covariance {first} is not"):
            check_covariances(P, "covariance")
    else:
        check_covariances(P, "covariance")
