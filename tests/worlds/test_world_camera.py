import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worlds import CameraRequest, MoveTo, Pose2D, UserMoveObject
from worlds.camera import CameraConfig, Frame, Target, shape_class
from worlds.geometry import camera_basis, focal_px
from worlds.oracle import silhouette_areas
from worlds.percepts import Technique
from worlds.scene import ObjectSpec
from worlds.world import BulletWorld

TARGET = ObjectSpec(
    "t",
    "target",
    "box",
    (0.1, 0.2, 0.25),
    (0.1, 0.6, 0.15, 1.0),
    technique=Technique.MARKER,
)
SCREEN = ObjectSpec("s", "screen", "box", (0.02, 0.3, 0.6), (0.7, 0.2, 0.2, 1.0))


class ScreenWorld(BulletWorld):
    """A target at 3 m and a screen that the test slides across the line of sight."""

    name = "screen"

    def _build(self, rng):
        self._surfaces = [
            self._add_static((2.0, 2.0, 0.01), (2.0, 0.0, -0.01), (0.6, 0.6, 0.6, 1.0))
        ]
        self._add(TARGET, (3.0, 0.0, 0.25))
        self._add(SCREEN, (2.0, 3.0, 0.6))
        return Pose2D(0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def screen_world():
    with ScreenWorld(seed=0) as world:
        yield world


def visible(world, screen_y: float):
    world.apply(UserMoveObject("s", 2.0, screen_y))
    return world.sense(CameraRequest("target"))


def test_the_camera_measures_colour_size_and_position(screen_world) -> None:
    (p,) = visible(screen_world, 3.0)
    assert 100.0 < p.attributes["hue"] < 140.0  # green
    # Width from the pixel extent and the depth: the 0.4 m face, seen front-on.
    assert p.attributes["width"] == pytest.approx(0.4, rel=0.15)
    # The visible centroid is on the front face, 0.1 m before the centre.
    camera_x = screen_world.true_pose().x
    assert p.position[0] - camera_x == pytest.approx(2.9, abs=0.1)
    assert abs(p.position[1]) < 0.08
    assert p.attributes["visible_fraction"] > 0.9
    assert p.technique is Technique.MARKER


def test_partial_occlusion_reduces_the_visible_fraction(screen_world) -> None:
    (clear,) = visible(screen_world, 3.0)
    (partial,) = visible(screen_world, 0.35)
    assert (
        partial.attributes["visible_fraction"]
        < clear.attributes["visible_fraction"] - 0.2
    )
    # Occlusion changes what is measured, too: the visible width shrinks.
    assert partial.attributes["width"] < clear.attributes["width"] - 0.05


def test_a_fully_occluded_object_gives_no_percept(screen_world) -> None:
    assert visible(screen_world, 0.0) == ()


def test_an_object_out_of_the_view_cone_gives_no_percept(screen_world) -> None:
    visible(screen_world, 3.0)
    screen_world.apply(MoveTo(Pose2D(0.0, 0.0, math.pi)))
    try:
        assert screen_world.sense(CameraRequest("target")) == ()
    finally:
        screen_world.reset(0)


def test_every_acquisition_is_counted_per_requested_class(screen_world) -> None:
    screen_world.reset(0)
    for _ in range(3):
        screen_world.sense(CameraRequest("target"))
    screen_world.sense(CameraRequest("screen"))
    assert screen_world.counters.camera == {"target": 3, "screen": 1}


def test_an_unknown_class_is_a_clear_error(screen_world) -> None:
    with pytest.raises(ValueError, match="no detector for 'dragon'.*known"):
        screen_world.sense(CameraRequest("dragon"))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"width": 4},
        {"fov_deg": 0.0},
        {"near": 2.0, "far": 1.0},
        {"min_pixels": 0},
        {"label_range": -1.0},
        {"label_facing_deg": 120.0},
    ],
)
def test_invalid_camera_parameters_are_rejected(kwargs: dict) -> None:
    with pytest.raises(ValueError):
        CameraConfig(**kwargs)


@pytest.mark.parametrize(
    ("w", "h", "shape"),
    [(0.1, 0.4, "tall"), (0.4, 0.1, "flat"), (0.3, 0.35, "compact")],
)
def test_shape_class_follows_the_aspect(w: float, h: float, shape: str) -> None:
    assert shape_class(w, h) == shape


@given(
    st.floats(1.0, 10.0),
    st.floats(0.02, 0.5),
    st.floats(0.02, 0.5),
    st.floats(0.02, 0.5),
    st.floats(-math.pi, math.pi),
)
def test_silhouette_area_of_a_face_on_box_is_its_projected_rectangle(
    d: float, hx: float, hy: float, hz: float, yaw: float
) -> None:
    # Orthographic limit: seen from far along its own axis, a box shows one face.
    spec = ObjectSpec("x", "x", "box", (hx, hy, hz), (0, 0, 0, 1))
    basis = camera_basis(yaw, 0.0)
    eye = -1000.0 * d * basis[0]
    frame = Frame(np.zeros((1, 1, 3)), np.zeros((1, 1)), np.zeros((1, 1)), eye, basis)
    config = CameraConfig(fov_deg=0.5, far=1e5)
    (area,) = silhouette_areas([Target(spec, (0,), np.zeros(3), yaw)], frame, config)
    f = focal_px(config.fov_deg, config.height)
    expected = (2 * hy * f / (1000.0 * d)) * (2 * hz * f / (1000.0 * d))
    assert area == pytest.approx(expected, rel=0.02)


def test_silhouette_areas_match_the_rendered_pixels(screen_world) -> None:
    screen_world.reset(0)
    frame = screen_world.head_frame()
    (target,) = screen_world._targets("target")
    (area,) = silhouette_areas([target], frame, screen_world.camera_config)
    pixels = np.count_nonzero(frame.seg == target.bodies[0])
    assert pixels == pytest.approx(area, rel=0.05)


@pytest.mark.parametrize("bad", [0.0, -0.01, float("inf")])
def test_top_surface_tolerance_must_be_positive(bad: float) -> None:
    with pytest.raises(ValueError, match="top_surface"):
        CameraConfig(top_surface=bad)
