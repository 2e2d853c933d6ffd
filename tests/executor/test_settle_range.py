"""The robot claims to stand before its target only when the measured range says so.

``near`` is the effect of the approach; the final images measure the range to
the target, with its uncertainty, and decide it: within the stand-off's
tolerance it is reported sensed, undecided it is looked at again and
re-approached, never claimed.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from executor.core.outcome import GoalAtom
from executor.experiments.robustness.conditions import Condition
from executor.runner import run_in_world, world_params
from executor.scenarios import scenario
from executor.scenarios.suitcase.truth import truth
from executor.trace import Trace
from executor.verification.goal_check import MEASURED
from executor.verification.ranging import Range, measured_range
from worlds import Pose2D


def test_a_range_decides_with_its_uncertainty() -> None:
    # 1.42 m from a 1.15 m stand-off with a 0.3 m tolerance: inside, but
    # 2 sigma of 7 cm reach beyond it, and 2 sigma short of it are inside
    undecided = Range(1.42, 0.07)
    assert not undecided.supports(1.15, 0.3) and not undecided.denies(1.15, 0.3)
    assert Range(1.25, 0.05).supports(1.15, 0.3)
    assert Range(1.62, 0.05).denies(1.15, 0.3)
    assert not Range(0.80, 0.01).supports(1.15, 0.3)  # too close to stand before


@pytest.mark.parametrize("bad", [(-0.1, 0.0), (1.0, math.nan), (math.inf, 0.1)])
def test_a_range_refuses_impossible_values(bad: tuple[float, float]) -> None:
    with pytest.raises(ValueError):
        Range(*bad)


def test_the_range_sigma_is_the_mean_covariance_along_the_line_of_sight() -> None:
    # three sightings along y: the line of sight's variance is the y one, 0.09 / 3
    points = np.array([[0.0, 1.0], [0.0, 1.3], [0.0, 1.6]])
    covs = np.stack([np.diag([0.01, 0.09])] * 3)
    r = measured_range(points, covs, (0.0, 0.0))
    assert math.isclose(r.metres, 1.3)
    assert math.isclose(r.sigma, math.sqrt(0.09 / 3))


def test_the_measured_range_keeps_the_robot_before_the_case() -> None:
    # seed 9649, noise x4, the oracle detector: after two re-approaches the
    # last three images placed c 1.42 m away, within 0.3 m of the 1.15 m
    # stand-off, and the run claimed to stand before c; it stood 1.46 m from
    # it, beyond the truth's 1.45 m. The range's 7 cm sigma leaves that
    # undecided: more images are taken and the robot re-approaches.
    spec = scenario("suitcase")
    options = {**Condition(noise_scale=4.0).options(), "detector": "oracle"}
    trace = Trace()
    with spec.make_world(seed=9649, **world_params(spec, options)) as world:
        report = run_in_world(
            spec, world, 9649, "absolute", trace=trace, options=options
        )
        verdict = truth(world, trace, report)
    assert any(r.get("undecided") == "c" for r in trace.of_kind("verify"))
    goal = {g.atom: g for g in report.goal}
    assert report.success, report.reason
    assert verdict.holds, verdict.detail
    assert goal["near c"] == GoalAtom("near c", "sensed", MEASURED, True)
    assert verdict.false_claims == ()


def _world(pose: Pose2D) -> SimpleNamespace:
    """A scripted suitcase world: c labelled at (2.5, 0), b at (2.5, -1)."""
    places = {"a": (4.0, 2.0, 0.2), "b": (2.5, -1.0, 0.2), "c": (2.5, 0.0, 0.2)}
    return SimpleNamespace(
        labelled="c",
        removed=set(),
        variant="default",
        true_pose=lambda: pose,
        true_position=lambda name: places[name],
    )


def _trace() -> SimpleNamespace:
    """A trace whose anchor of c ended on c."""
    records = [{"symbol": "c", "position": [2.51, 0.02, 0.2]}]
    return SimpleNamespace(of_kind=lambda kind: records if kind == "anchoring" else [])


@pytest.mark.parametrize(
    ("x", "false_claims"),
    [(1.30, 0), (1.03, 1)],  # 1.20 m from c, then 1.47 m: beyond the 1.45 m
)
def test_a_near_reported_sensed_is_scored(x: float, false_claims: int) -> None:
    report = SimpleNamespace(
        success=True,
        reason="",
        goal=(
            GoalAtom("near c", "sensed", MEASURED, True),
            GoalAtom("white-label c", "sensed", "observed", True),
        ),
    )
    verdict = truth(_world(Pose2D(x, 0.0, 0.0)), _trace(), report)
    assert len(verdict.false_claims) == false_claims, verdict.false_claims
    assert all(c.startswith("near c (sensed true)") for c in verdict.false_claims)
