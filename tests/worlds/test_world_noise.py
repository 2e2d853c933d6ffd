import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from worlds import CameraRequest, make_world
from worlds.camera import CameraConfig
from worlds.noise import NOISE, NoiseModel, perturb_attributes, perturb_position
from worlds.percepts import Technique

ALPHA = 1e-3  # two-sided χ² bounds; a false alarm once in a thousand seeds


def chi2_bounds(n: int) -> tuple[float, float]:
    """Bounds on (n - 1) s² / σ² for n normal samples."""
    return stats.chi2.ppf(ALPHA / 2, n - 1), stats.chi2.ppf(1 - ALPHA / 2, n - 1)


@pytest.mark.parametrize("technique", list(Technique)[:3])
def test_sampled_position_noise_matches_sigma(technique: Technique) -> None:
    model = NOISE[technique]
    rng = np.random.default_rng(11)
    n = 2000
    samples = np.array([perturb_position(np.zeros(3), model, rng) for _ in range(n)])
    lo, hi = chi2_bounds(n)
    for axis, var in enumerate(model.position_var):
        statistic = (n - 1) * samples[:, axis].var(ddof=1) / var
        assert lo < statistic < hi, (axis, statistic)


def test_seed_variances_are_the_defaults() -> None:
    # Seed 000, Sec. III: O1 (cart, marker) and O2 (holder) σ².
    assert NOISE[Technique.MARKER].position_var[:2] == (0.000225, 0.0004)
    assert NOISE[Technique.COLOUR_SEGMENTATION].position_var[:2] == (0.001, 0.0008)
    assert NOISE[Technique.MARKER].yaw_var == 5.0


def test_camera_percepts_scatter_with_the_configured_sigma() -> None:
    # A still scene renders the same pixels each time: the spread is the noise.
    with make_world("clutter", n=1, seed=4) as world:
        xs = np.array(
            [world.sense(CameraRequest("thing"))[0].position for _ in range(60)]
        )
    var = NOISE[Technique.COLOUR_SEGMENTATION].position_var
    lo, hi = chi2_bounds(len(xs))
    for axis in range(3):
        statistic = (len(xs) - 1) * xs[:, axis].var(ddof=1) / var[axis]
        assert lo < statistic < hi


def test_missed_detections_follow_the_configured_probability() -> None:
    camera = CameraConfig(miss_probability=0.3)
    with make_world("clutter", n=4, seed=1, camera=camera) as world:
        seen = sum(len(world.sense(CameraRequest("thing"))) for _ in range(25))
    trials = 4 * 25
    lo, hi = stats.binom.ppf([ALPHA / 2, 1 - ALPHA / 2], trials, 0.7)
    assert lo <= seen <= hi


@pytest.mark.parametrize(
    "args",
    [
        ((-1.0, 0.0, 0.0), 0.0, 0.0, 0.0, 0.0),
        ((0.0, 0.0, 0.0), float("nan"), 0.0, 0.0, 0.0),
        ((0.0, 0.0, 0.0), 0.0, -0.1, 0.0, 0.0),
        ((0.0, 0.0, 0.0), 0.0, 0.0, 0.0, -1.0),
        ((0.0, 0.0), 0.0, 0.0, 0.0, 0.0),
    ],
)
def test_negative_or_malformed_noise_is_rejected(args: tuple) -> None:
    with pytest.raises(ValueError):
        NoiseModel(*args)


@pytest.mark.parametrize("p", [-0.1, 1.5, float("nan")])
def test_miss_probability_outside_unit_interval_is_rejected(p: float) -> None:
    with pytest.raises(ValueError, match="miss_probability"):
        CameraConfig(miss_probability=p)


unit = st.floats(0.0, 1.0)


@given(
    hue=st.floats(0.0, 359.999),
    sat=unit,
    val=unit,
    width=st.floats(1e-3, 10.0),
    height=st.floats(1e-3, 10.0),
    yaw=st.floats(0.0, 179.999),
    seed=st.integers(0, 2**32 - 1),
)
def test_perturbed_attributes_stay_in_their_ranges(
    hue, sat, val, width, height, yaw, seed
):
    attributes = {
        "hue": hue,
        "saturation": sat,
        "value": val,
        "width": width,
        "height": height,
        "size": max(width, height),
        "yaw": yaw,
    }
    out = perturb_attributes(
        attributes, NOISE[Technique.STEREO], np.random.default_rng(seed)
    )
    assert 0.0 <= out["hue"] < 360.0
    assert 0.0 <= out["saturation"] <= 1.0 and 0.0 <= out["value"] <= 1.0
    assert out["width"] > 0.0 and out["height"] > 0.0
    assert out["size"] == max(out["width"], out["height"])
    assert 0.0 <= out["yaw"] < 180.0
    assert all(math.isfinite(v) for v in out.values())
