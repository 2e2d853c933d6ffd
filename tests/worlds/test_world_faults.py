"""The robustness knobs on every world: noise scale, misses, failures, false positives."""

import hashlib

import numpy as np
import pytest

from worlds import (
    WORLDS,
    CameraRequest,
    Faults,
    MoveTo,
    NoseRequest,
    Pose2D,
    check_world,
    make_world,
)

NAMES = sorted(WORLDS)
SMALL = {"library": {"n": 3}, "clutter": {"n": 6}}


def world(name, seed=0, detector=None, **faults):
    return make_world(
        name,
        seed=seed,
        faults=Faults(**faults),
        detector=detector,
        **SMALL.get(name, {}),
    )


def look(w, images=1):
    """Return every head-camera percept of every category over ``images`` images."""
    out = []
    for _ in range(images):
        for category in w.categories:
            out.extend(w.sense(CameraRequest(category)))
    return out


def digest(percepts) -> str:
    h = hashlib.sha256()
    for p in percepts:
        attrs = sorted(p.attributes.items())
        h.update(repr((p.percept_id, p.category, attrs, p.position, p.bbox)).encode())
    return h.hexdigest()


@pytest.mark.parametrize("detector", ["pixels", "oracle"])
@pytest.mark.parametrize("name", NAMES)
def test_noise_scale_multiplies_every_deviation(name, detector):
    positions, covs = {}, {}
    for k in (0.0, 1.0, 2.0):
        with world(name, noise_scale=k, detector=detector) as w:
            percepts = look(w)
            positions[k] = np.array([p.position for p in percepts])
            covs[k] = np.array([p.position_cov for p in percepts])
            motion, nose, push = (
                w.robot_config.motion,
                w.robot_config.nose,
                w.robot_config.user_move_sd,
            )
            default = type(w).default_robot()
            assert motion.trans_sd_per_m == pytest.approx(
                default.motion.trans_sd_per_m * k
            )
            assert motion.rot_sd_per_rad == pytest.approx(
                default.motion.rot_sd_per_rad * k
            )
            assert nose == default.nose.scaled(k)
            assert push == pytest.approx(tuple(v * k for v in default.user_move_sd))
    assert positions[1.0].size, f"{name}: nothing seen from the start"
    # The same draws, scaled: z_K - z_0 = K (z_1 - z_0).
    np.testing.assert_allclose(
        positions[2.0] - positions[0.0],
        2.0 * (positions[1.0] - positions[0.0]),
        atol=1e-9,
    )
    if detector == "oracle":  # the injected noise's variance, scaled
        np.testing.assert_allclose(covs[2.0], 4.0 * covs[1.0])
        assert np.all(covs[0.0] == 0.0)
    else:  # the estimate's calibrated covariance plus K² times the sensor noise's
        assert np.all(np.linalg.eigvalsh(covs[1.0] - covs[0.0]) > 0.0)
        np.testing.assert_allclose(
            covs[2.0] - covs[0.0], 4.0 * (covs[1.0] - covs[0.0]), atol=1e-12
        )


def test_noise_scale_reaches_odometry_and_the_nose():
    errors, spread = {}, {}
    for k in (1.0, 3.0):
        with world("coffee", seed=2, noise_scale=k) as w:
            w.apply(MoveTo(Pose2D(0.5, 0.0, 0.0)))
            t = w.true_pose()
            errors[k] = np.hypot(t.x - 0.5, t.y)
            readings = [w.sense(NoseRequest())[0] for _ in range(40)]
            spread[k] = np.std([r.attributes["odour_0"] for r in readings])
    assert errors[3.0] == pytest.approx(3.0 * errors[1.0], rel=1e-6)
    assert spread[3.0] > 2.0 * spread[1.0]  # clipped at zero, so not exactly 3


@pytest.mark.parametrize("name", NAMES)
def test_miss_one_hides_every_object(name):
    with world(name) as w:
        assert look(w)
    with world(name, miss=1.0) as w:
        assert look(w, images=2) == []
        assert sum(w.counters.camera.values()) == 2 * len(w.categories)


@pytest.mark.parametrize("name", NAMES)
def test_miss_rate_drops_some_percepts(name):
    with world(name) as w:
        full = len(look(w, images=4))
    with world(name, miss=0.5) as w:
        half = len(look(w, images=4))
    assert 0 < half < full


@pytest.mark.parametrize("name", NAMES)
def test_detection_failure_empties_whole_acquisitions(name):
    with world(name, detection_failure=0.6) as w:
        empty = 0
        for _ in range(10):
            got = w.sense(CameraRequest(w.categories[0]))
            empty += not got
        assert w.counters.failed[w.categories[0]] == empty
        assert 0 < empty < 10  # every world applies the rate, traffic's too


@pytest.mark.parametrize("name", NAMES)
def test_false_positives_add_percepts_of_the_requested_class(name):
    with world(name) as w:
        clean = look(w, images=3)
    with world(name, false_positives=4.0) as w:
        noisy = []
        for category in w.categories:
            for _ in range(3):
                got = w.sense(CameraRequest(category))
                assert all(p.category == category for p in got)
                noisy.extend(got)
    assert len(noisy) > len(clean)


def test_spurious_cups_look_like_cups():
    with world("coffee") as w:
        clean = w.sense(CameraRequest("cup"))
    with world("coffee", seed=0, false_positives=6.0) as w:
        noisy = w.sense(CameraRequest("cup"))
    assert len(noisy) > len(clean)
    assert all(p.category == "cup" for p in noisy)
    assert all(p.attributes["saturation"] < 0.3 for p in noisy)  # white, as cups are


@pytest.mark.parametrize("detector", ["pixels", "oracle"])
def test_confusion_lets_the_table_fire_the_cup_detector(detector):
    with world("coffee", detector=detector) as w:
        clean = w.sense(CameraRequest("cup"))
    with world("coffee", confusion=1.0, detector=detector) as w:
        confused = w.sense(CameraRequest("cup"))
    assert len(confused) == len(clean) + 1
    big = max(confused, key=lambda p: p.attributes["size"])
    assert big.category == "cup" and big.attributes["size"] > 0.5  # the table


@pytest.mark.parametrize("detector", ["pixels", "oracle"])
def test_split_cuts_an_object_in_two(detector):
    with world("suitcase", detector=detector) as w:
        clean = w.sense(CameraRequest("suitcase"))
    with world("suitcase", split=1.0, detector=detector) as w:
        split = w.sense(CameraRequest("suitcase"))
    assert len(split) == 2 * len(clean)
    assert max(p.attributes["size"] for p in split) < max(
        p.attributes["size"] for p in clean
    )


def test_merge_joins_touching_look_alikes_of_the_pixel_detector():
    # Two cups side by side: the segmenter keeps them apart, the knob joins them.
    from worlds.custom import CustomWorld, cylinder
    from worlds.layout import Layout, Placed, Scenery

    def cups(**faults):
        white = (0.92, 0.92, 0.9, 1.0)
        layout = Layout(
            (
                Placed(cylinder("a", "thing", 0.05, 0.12, white), 1.2, 0.052),
                Placed(cylinder("b", "thing", 0.05, 0.12, white), 1.2, -0.052),
            ),
            (Scenery((0.6, 0.6, 0.01), (1.3, 0.0, -0.01), (0.55, 0.55, 0.5, 1.0)),),
        )
        # Named clutter: the clutter world's trained detector ("thing").
        return CustomWorld(
            layout,
            name="clutter",
            seed=0,
            detector="pixels",
            faults=Faults(**faults),
        )

    with cups() as w:
        clean = w.sense(CameraRequest("thing"))
    with cups(merge=1.0) as w:
        merged = w.sense(CameraRequest("thing"))
    assert len(clean) == 2 and len(merged) == 1


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_and_knobs_give_the_same_percepts(name):
    knobs = dict(
        noise_scale=2.0,
        miss=0.2,
        detection_failure=0.2,
        false_positives=1.0,
        confusion=0.2,
        merge=0.5,
        split=0.2,
    )
    runs = []
    for _ in range(2):
        with world(name, seed=5, **knobs) as w:
            runs.append(digest(look(w, images=3)))
    assert runs[0] == runs[1]


@pytest.mark.parametrize("name", NAMES)
def test_worlds_with_every_fault_pass_the_conformance_check(name):
    w = world(name, miss=0.2, false_positives=2.0, confusion=0.3, merge=0.5, split=0.3)
    check_world(w, 1)  # closes the world


@pytest.mark.parametrize(
    "knobs, message",
    [
        ({"miss": 1.5}, "miss"),
        ({"detection_failure": 1.0}, "detection_failure"),
        ({"false_positives": -1.0}, "false_positives"),
        ({"noise_scale": float("nan")}, "noise_scale"),
        ({"split": "lots"}, "split"),
    ],
)
def test_bad_knobs_are_refused(knobs, message):
    with pytest.raises(ValueError, match=message):
        Faults(**knobs)


def test_a_world_refuses_faults_that_are_not_sensor_faults():
    with pytest.raises(ValueError, match="Faults"):
        make_world("coffee", faults={"miss": 0.3})


def test_default_faults_change_nothing():
    with make_world("coffee", seed=4) as w:
        plain = digest(look(w, images=2))
    with make_world("coffee", seed=4, faults=Faults()) as w:
        assert digest(look(w, images=2)) == plain


def test_traffic_sources_follow_the_measured_segmentation():
    with world("traffic", split=1.0, false_positives=3.0) as w:
        percepts = w.sense(CameraRequest("car"))
        sources = [w.percept_source(p.percept_id) for p in percepts]
    assert {"car1", "car2"} & set(sources)  # the parts of a split car
    assert None in sources  # spurious cars have no source
    assert len(percepts) > sum(s is not None for s in sources)


def test_a_custom_world_takes_the_knobs_too():
    from worlds.custom import CustomWorld, cylinder
    from worlds.layout import Layout, Placed, Scenery

    mug = cylinder("mug", "cup", 0.04, 0.1, (0.92, 0.92, 0.9, 1.0))
    layout = Layout(
        objects=(Placed(mug, 1.0, 0.0),),
        scenery=(Scenery((2.0, 2.0, 0.01), (1.0, 0.0, -0.01), (0.6, 0.6, 0.55, 1.0)),),
    )
    with CustomWorld(layout, seed=0) as w:
        assert len(w.sense(CameraRequest("cup"))) == 1
    with CustomWorld(layout, seed=0, faults=Faults(miss=1.0)) as w:
        assert w.sense(CameraRequest("cup")) == ()
    with CustomWorld(layout, seed=0, faults=Faults(false_positives=5.0)) as w:
        assert len(w.sense(CameraRequest("cup"))) > 1
