"""The pixel detector: labels read from pixels, held-out classification, calibration.

Truth (poses, the id buffer) is used here to place the robot and to score; the
detector itself sees the rendered colour and depth only (``test_no_oracle``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import worlds
from worlds.contract import CameraRequest
from worlds.detector_score import score
from worlds.detector_training import BENCH_SEEDS, collect
from worlds.geometry import Pose2D


def _stand_before(world, name: str, distance: float, off_deg: float) -> None:
    """Put the robot ``distance`` m from the object, ``off_deg`` off its front."""
    obj = world._objects[name]
    bearing = obj.yaw + math.radians(off_deg)
    x = obj.position[0] + distance * math.cos(bearing)
    y = obj.position[1] + distance * math.sin(bearing)
    heading = math.atan2(obj.position[1] - y, obj.position[0] - x)
    world._truth = world._belief = Pose2D(x, y, heading)
    world._sync_robot()


def _percept_of(world, name: str, category: str):
    """Return the percept nearest to the object's true centre (the test's truth)."""
    truth = world._truth.to_frame(world._objects[name].position[None, :])[0]
    percepts = world.sense(CameraRequest(category))
    assert percepts, "nothing seen"
    return min(percepts, key=lambda p: np.linalg.norm(np.subtract(p.position, truth)))


@pytest.fixture(scope="module")
def suitcases():
    world = worlds.make_world("suitcase", seed=5, label="b", detector="pixels")
    yield world
    world.close()


@pytest.mark.parametrize("off_deg", [0.0, 25.0, -25.0])
def test_a_facing_label_is_read(suitcases, off_deg: float) -> None:
    _stand_before(suitcases, "b", 1.0, off_deg)
    assert _percept_of(suitcases, "b", "suitcase").attributes.get("label") == 1.0


def test_no_label_is_read_as_none(suitcases) -> None:
    _stand_before(suitcases, "c", 1.2, 0.0)  # the whole front in view
    assert _percept_of(suitcases, "c", "suitcase").attributes.get("label") == 0.0


def test_a_face_cut_by_the_border_without_a_label_showing_is_unreadable(
    suitcases,
) -> None:
    _stand_before(suitcases, "c", 0.95, 0.0)  # the lower half below the image
    assert "label" not in _percept_of(suitcases, "c", "suitcase").attributes


@pytest.mark.parametrize("off_deg", [65.0, -70.0])
def test_a_label_at_a_grazing_angle_is_not_readable(suitcases, off_deg: float) -> None:
    _stand_before(suitcases, "b", 1.0, off_deg)
    assert "label" not in _percept_of(suitcases, "b", "suitcase").attributes


@pytest.mark.parametrize("off_deg", [40.0, -45.0])
def test_a_front_without_a_label_turned_away_is_not_read_absent(
    suitcases, off_deg: float
) -> None:
    # the label's pixels thin out at a steep angle: no label there is unsure
    _stand_before(suitcases, "c", 1.15, off_deg)
    assert "label" not in _percept_of(suitcases, "c", "suitcase").attributes


@pytest.mark.parametrize(("name", "off_deg"), [("b", 20.0), ("c", 0.0), ("c", 180.0)])
def test_the_reading_gives_the_heading_of_the_face_read(
    suitcases, name: str, off_deg: float
) -> None:
    _stand_before(suitcases, name, 1.15, off_deg)
    percept = _percept_of(suitcases, name, "suitcase")
    robot = suitcases._truth.yaw
    face = math.radians(percept.attributes["label_face"]) + robot
    normal = suitcases._objects[name].yaw + math.radians(0.0 if off_deg < 90 else 180.0)
    assert abs(math.remainder(face - normal, 2 * math.pi)) < math.radians(10.0)


def test_a_label_too_far_is_not_readable(suitcases) -> None:
    _stand_before(suitcases, "b", 2.2, 0.0)
    assert "label" not in _percept_of(suitcases, "b", "suitcase").attributes


@pytest.mark.parametrize(
    ("name", "params"),
    [("suitcase", {}), ("coffee", {}), ("library", {"n": 20}), ("traffic", {})],
)
def test_the_classifier_holds_on_held_out_renders(name: str, params: dict) -> None:
    """Seeds it was never trained or calibrated on: most regions classed right."""
    with worlds.make_world(name, seed=0, detector="pixels", **params) as world:
        classifier = world._pixels.classifier
        right = total = 0
        for _, view in collect(
            world, range(BENCH_SEEDS + 50, BENCH_SEEDS + 52), views=4
        ):
            predicted = classifier.predict(view.features)
            big = view.stats["pixels"] >= 50
            right += sum(
                p == t for p, t, b in zip(predicted, view.truth, big, strict=True) if b
            )
            total += int(big.sum())
    assert total > 10
    assert right / total >= 0.9


def test_the_calibration_covers_the_errors() -> None:
    """About 95% of position errors fall inside the reported 95% ellipse."""
    with worlds.make_world("coffee", seed=0, detector="pixels") as world:
        result = score(
            world, world._pixels, range(BENCH_SEEDS + 60, BENCH_SEEDS + 64), 6
        )
    inside = sum(c.inside for c in result.classes.values())
    located = sum(c.located for c in result.classes.values())
    assert located >= 30
    assert 0.8 <= inside / located <= 1.0


def _seed_biased_errors(seeds: range, rng: np.random.Generator) -> list:
    """Errors that share a per-seed offset (5 cm) around a 1 cm spread, at 1.2 m.

    The estimate's own errors, no sensor noise on top.
    """
    from worlds.detector_fit import Sample

    out = []
    for seed in seeds:
        offset = rng.normal(0.0, 0.05, 3)
        for _ in range(5):
            error = offset + rng.normal(0.0, 0.01, 3)
            out.append(
                Sample("camera", "box", 1.2, error, 0.0, 0.0, seed, clean=error)
            )
    return out


def test_the_calibration_scale_is_what_a_fresh_seed_sees() -> None:
    """Errors correlated within a seed, ten calibration seeds: fresh seeds covered.

    Scored in-sample, the scale would leave about 85% of fresh errors inside.
    """
    from worlds.calibration import distance_bin
    from worlds.detector_fit import CHI2_95, fit_calibration

    coverage = []
    for draw in range(10):
        rng = np.random.default_rng(draw)
        fitted = fit_calibration(_seed_biased_errors(range(10), rng), "w")
        found = fitted["w/camera/box"].bins[distance_bin(1.2)]
        assert found is not None
        bias, var = np.array(found.bias), np.array(found.var)
        fresh = _seed_biased_errors(range(100, 200), rng)
        d2 = np.array([(((s.error - bias) ** 2) / var).sum() for s in fresh])
        coverage.append(float(np.mean(d2 < CHI2_95)))
    assert 0.92 <= float(np.mean(coverage)) <= 0.99


@pytest.fixture(scope="module")
def library():
    world = worlds.make_world("library", n=20, seed=7, detector="pixels")
    yield world
    world.close()


@pytest.mark.parametrize("name", ["holder", "cart"])
def test_a_box_yaw_is_its_long_axis_from_the_station(library, name: str) -> None:
    """The top face's principal axis: the holder's front face does not turn it."""
    (percept,) = library.sense(CameraRequest(name))
    truth = math.degrees(library.true_long_axis(name) - library.true_pose().yaw)
    error = (percept.attributes["yaw"] - truth + 90.0) % 180.0 - 90.0
    assert abs(error) < 15.0


def test_the_yaw_variance_is_the_calibrated_one_of_the_view(library) -> None:
    (percept,) = library.sense(CameraRequest("cart"))
    reported = library.reported_yaw_variance(percept)
    noise = library._pixels.sensors["cart"].noise
    entry = library._pixels.errors("camera", "cart")
    views = {b.yaw_var for row in entry.views for b in row if b is not None}
    # A bin's estimate variance, the sensor's noise on top.
    assert min(abs(reported - noise.yaw_var - v) for v in views) < 1e-9
    assert reported - noise.yaw_var != pytest.approx(
        entry.at(percept.attributes["distance"]).yaw_var
    )  # the view's, not the distance's over every aspect


def test_the_hand_camera_is_calibrated_by_distance_only(library) -> None:
    """Looking straight down, a ray has no bearing: no aspect, no view bins."""
    assert library._pixels.errors("hand_camera", "book").views == ()
    assert library._pixels.errors("camera", "book").views


def test_a_percept_of_an_older_image_has_no_yaw_variance(library) -> None:
    (old,) = library.sense(CameraRequest("cart"))
    library.sense(CameraRequest("holder"))
    with pytest.raises(ValueError, match="latest acquisition"):
        library.reported_yaw_variance(old)


def test_a_view_bin_needs_enough_errors_else_its_distance_bin_answers() -> None:
    from worlds.calibration import (
        ASPECT_BINS,
        DISTANCE_BINS,
        MIN_VIEW_SAMPLES,
        VIEW_DISTANCE_BINS,
        ClassCalibration,
        ErrorBin,
        aspect_bin,
        distance_bin,
    )

    def error_bin(count: int, yaw_var: float) -> ErrorBin:
        return ErrorBin(count, (0.0, 0.0, 0.0), (1e-4, 1e-4, 1e-4), yaw_var, 0.0)

    bins = [None] * (len(DISTANCE_BINS) + 1)
    bins[distance_bin(1.2)] = error_bin(100, 50.0)
    views = [[None] * (len(ASPECT_BINS) + 1) for _ in range(len(VIEW_DISTANCE_BINS) + 1)]
    views[distance_bin(1.2, VIEW_DISTANCE_BINS)][aspect_bin(10.0)] = error_bin(
        MIN_VIEW_SAMPLES, 2.0
    )
    views[distance_bin(1.2, VIEW_DISTANCE_BINS)][aspect_bin(80.0)] = error_bin(
        MIN_VIEW_SAMPLES - 1, 3.0
    )
    entry = ClassCalibration(tuple(bins), tuple(tuple(row) for row in views))
    assert entry.at(1.2, 10.0).yaw_var == 2.0
    assert entry.at(1.2, 80.0).yaw_var == 50.0  # too few errors in that view
    assert entry.at(1.2).yaw_var == 50.0
    assert entry.at(3.0, 10.0).yaw_var == 50.0  # no view there: the nearest distance
