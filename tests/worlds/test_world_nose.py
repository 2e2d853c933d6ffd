import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worlds import MoveTo, NoseRequest, Pose2D, RobotConfig, Wait, make_world
from worlds.coffee import ODOURS
from worlds.coffee.readings import FIRST_WORLD_SEED, collect_readings
from worlds.nose import (
    ATTRIBUTES,
    CHANNELS,
    COMPOUNDS,
    SENSITIVITY,
    NoseConfig,
    NoseDrift,
    concentrations,
    draw_drift,
    odour_reading,
    response,
)

STILL = NoseDrift((0.0,) * 8, (0.0,) * 8, (1.0,) * 8, 0.0)
QUIET = NoseConfig(noise_sd=0.0)


def reading(world) -> np.ndarray:
    (percept,) = world.sense(NoseRequest())
    return np.array([percept.attributes[a] for a in ATTRIBUTES])


@given(
    st.floats(0.0, 0.6),
    st.lists(st.floats(0.0, 2.0), min_size=6, max_size=6),
)
def test_the_nose_smells_only_within_its_reach(d: float, emission) -> None:
    c = concentrations(np.zeros(3), [(np.array([d, 0.0, 0.0]), tuple(emission))], 0.3)
    if d >= 0.3:
        assert not c.any()
    else:
        assert np.allclose(c, np.array(emission) * (1.0 - d / 0.3))


@given(st.lists(st.floats(0.0, 3.0), min_size=6, max_size=6), st.integers(0, 5))
def test_every_channel_rises_with_every_compound(c, j) -> None:
    more = np.array(c)
    more[j] += 0.5
    assert np.all(response(more) > response(np.array(c)))


def test_channels_are_cross_sensitive_not_one_compound_each() -> None:
    # Each pure compound moves every channel, and no two compounds give
    # proportional response patterns (so a single number could not tell them).
    patterns = [response(np.eye(len(COMPOUNDS))[j]) for j in range(len(COMPOUNDS))]
    assert all(np.all(p > 0.0) for p in patterns)
    units = [p / np.linalg.norm(p) for p in patterns]
    for i in range(len(units)):
        for k in range(i + 1, len(units)):
            assert 0.2 < float(units[i] @ units[k]) < 0.99
    assert SENSITIVITY.shape == (len(CHANNELS), len(COMPOUNDS))
    coffee, chocolate = (response(np.array(ODOURS[k])) for k in ("coffee", "chocolate"))
    assert np.all(coffee > 0.0) and np.all(chocolate > 0.0)


def test_the_baseline_drifts_linearly_with_time() -> None:
    drift = NoseDrift((0.1,) * 8, tuple(np.linspace(-1e-4, 1e-4, 8)), (1.0,) * 8, 0.0)
    rng = np.random.default_rng(0)
    early = odour_reading(np.zeros(6), drift, 0.0, QUIET, rng)
    late = odour_reading(np.zeros(6), drift, 3600.0, QUIET, rng)
    assert np.allclose(late - early, np.array(drift.rate) * 3600.0)
    assert np.allclose(early, 1.1)


def test_the_gain_scales_the_response_not_the_baseline() -> None:
    c = np.array(ODOURS["coffee"]) * 0.8
    weak = NoseDrift((0.0,) * 8, (0.0,) * 8, (0.5,) * 8, 0.0)
    rng = np.random.default_rng(0)
    full = odour_reading(c, STILL, 0.0, QUIET, rng) - 1.0
    half = odour_reading(c, weak, 0.0, QUIET, rng) - 1.0
    assert np.allclose(half, full / 2.0)


def test_a_sensor_unit_is_drawn_per_seed_and_reproduced() -> None:
    config = NoseConfig()
    a = draw_drift(config, np.random.default_rng(1))
    b = draw_drift(config, np.random.default_rng(1))
    c = draw_drift(config, np.random.default_rng(2))
    assert a == b and a != c
    assert config.humidity[0] <= a.humidity <= config.humidity[1]


def test_scaling_multiplies_every_deviation() -> None:
    config = NoseConfig().scaled(3.0)
    base = NoseConfig()
    assert config.noise_sd == pytest.approx(3 * base.noise_sd)
    assert config.offset_sd == pytest.approx(3 * base.offset_sd)
    assert config.gain_sd == pytest.approx(3 * base.gain_sd)
    assert config.drift_sd == pytest.approx(3 * base.drift_sd)
    assert config.humidity == base.humidity
    still = draw_drift(NoseConfig().scaled(0.0), np.random.default_rng(5))
    assert set(still.offset) == {0.0} and set(still.gain) == {1.0}


@pytest.mark.parametrize(
    "make",
    [
        lambda: NoseConfig(noise_sd=-0.1),
        lambda: NoseConfig(drift_sd=float("inf")),
        lambda: NoseConfig(humidity=(0.5, 0.1)),
        lambda: NoseConfig().scaled(-1.0),
        lambda: NoseDrift((0.0,) * 3, (0.0,) * 8, (1.0,) * 8, 0.0),
        lambda: NoseDrift((0.0,) * 8, (0.0,) * 8, (0.0,) * 8, 0.0),
        lambda: concentrations(np.zeros(3), [], 0.0),
        lambda: concentrations(np.zeros(3), [(np.zeros(3), (1.0, 2.0))], 0.3),
    ],
)
def test_bad_nose_parameters_are_rejected(make) -> None:
    with pytest.raises(ValueError):
        make()


def test_the_world_nose_is_seeded_drifts_and_carries_only_channels() -> None:
    with make_world("coffee", seed=3) as world:
        x, y, _ = world.true_position("cup1")
        world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        (percept,) = world.sense(NoseRequest())
        assert tuple(percept.attributes) == ATTRIBUTES
        assert percept.category == "odour" and percept.sensor == "nose"
        first = reading(world)
        world.apply(Wait(1e5))  # a day later: the baseline has moved
        later = reading(world)
        world.reset(3)
        world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        assert np.array_equal(
            np.array([percept.attributes[a] for a in ATTRIBUTES]), reading(world)
        )
    assert np.abs(later - first).max() > 0.1
    with make_world("coffee", seed=4) as other:
        other.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        assert not np.array_equal(reading(other), first)


def test_a_noiseless_nose_in_clean_air_reads_its_baseline() -> None:
    robot = RobotConfig(nose=NoseConfig(0.0, 0.0, 0.0, 0.0, (0.0, 0.0)))
    with make_world("coffee", seed=0, robot=robot) as world:
        assert np.allclose(reading(world), 1.0)  # nothing within reach at the start


def test_collected_readings_are_labelled_by_the_nearest_cup_and_reproduced() -> None:
    a = collect_readings(7, worlds=3, per_world=4)
    b = collect_readings(7, worlds=3, per_world=4)
    c = collect_readings(8, worlds=3, per_world=4)
    assert len(a) == 12 and a.channels == ATTRIBUTES
    assert np.array_equal(a.readings, b.readings) and np.array_equal(a.labels, b.labels)
    assert not np.array_equal(a.readings, c.readings)
    assert set(a.labels.tolist()) == {"coffee", "chocolate"}
    assert len(set(a.worlds.tolist())) == 3 and a.worlds.min() >= FIRST_WORLD_SEED
    assert a.distances.max() < 0.3  # every reading is within the nose's reach
    # alternating cups: half the readings of each world are of each drink
    for w in set(a.worlds.tolist()):
        assert (
            sorted(a.labels[a.worlds == w].tolist())
            == ["chocolate"] * 2 + ["coffee"] * 2
        )


def test_collection_rejects_bad_counts() -> None:
    with pytest.raises(ValueError, match="worlds >= 1"):
        collect_readings(0, worlds=0)
    with pytest.raises(ValueError, match="max_offset"):
        collect_readings(0, worlds=1, max_offset=-1.0)
