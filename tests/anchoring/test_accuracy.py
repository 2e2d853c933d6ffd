"""Eq. 1 accuracy: per-axis and ε-box readings, and the requirement value."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring import accuracy
from anchoring.accuracy import AccuracyRequirement, axis_accuracy, region_accuracy


def test_doctests_pass() -> None:
    result = doctest.testmod(accuracy)
    assert result.attempted > 0
    assert result.failed == 0


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(1e-3, 1.0))
def test_accuracies_are_probabilities_and_region_is_below_axes(
    seed: int, eps: float
) -> None:
    rng = np.random.default_rng(seed)
    root = rng.normal(size=(3, 3)) * 0.1
    cov = root @ root.T + 1e-4 * np.eye(3)
    lim = np.full(3, eps)
    axes = axis_accuracy(cov, lim)
    region = region_accuracy(cov, lim)
    assert np.all((axes >= 0.0) & (axes <= 1.0))
    assert 0.0 <= region <= 1.0
    assert region <= axes.min() + 1e-4


def test_region_accuracy_matches_sampling_for_correlated_errors() -> None:
    rng = np.random.default_rng(3)
    cov = np.array([[1e-4, 8e-5], [8e-5, 1e-4]])
    eps = np.array([0.01, 0.01])
    samples = rng.multivariate_normal(np.zeros(2), cov, size=200_000)
    empirical = np.mean(np.all(np.abs(samples) < eps, axis=1))
    assert region_accuracy(cov, eps) == pytest.approx(empirical, abs=5e-3)


def test_accuracy_falls_as_variance_grows() -> None:
    req = AccuracyRequirement((0.01, 0.01, np.inf))
    values = [req.accuracy(np.diag([v, v, 1.0])) for v in (1e-6, 1e-5, 1e-4, 1e-3)]
    assert values == sorted(values, reverse=True)
    assert req.met_by(np.diag([1e-6, 1e-6, 1.0]))
    assert not req.met_by(np.diag([1e-3, 1e-3, 1.0]))


def test_modes_differ_as_documented() -> None:
    cov = np.diag([1e-4, 1e-4])
    region = AccuracyRequirement((0.01, 0.01), mode="region").accuracy(cov)
    axes = AccuracyRequirement((0.01, 0.01), mode="axes").accuracy(cov)
    assert region == pytest.approx(axes**2)


def test_all_infinite_tolerances_give_certainty() -> None:
    assert region_accuracy(np.eye(2), np.array([np.inf, np.inf])) == 1.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"epsilon": ()}, "at least one"),
        ({"epsilon": (0.01, 0.0)}, "positive"),
        ({"epsilon": (0.01, float("nan"))}, "positive"),
        ({"level": 1.0}, "level"),
        ({"level": 0.0}, "level"),
        ({"mode": "ellipse"}, "mode"),
    ],
)
def test_requirement_checks_fire(kwargs: dict, message: str) -> None:
    args = {"epsilon": (0.01, 0.01), "level": 0.9}
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        AccuracyRequirement(**args)


def test_requirement_refuses_mismatched_covariance() -> None:
    with pytest.raises(ValueError, match="does not match"):
        AccuracyRequirement((0.01, 0.01)).accuracy(np.eye(3))
