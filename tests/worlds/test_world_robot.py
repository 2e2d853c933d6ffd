import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from worlds import (
    CameraRequest,
    Grasp,
    HandCameraRequest,
    MoveTo,
    Place,
    Pose2D,
    Technique,
    UserMoveObject,
    make_world,
)
from worlds.nose import NoseConfig
from worlds.robot import ArmConfig, MotionNoise, RobotConfig, grasp_reaches, move


@pytest.fixture()
def coffee():
    with make_world("coffee", seed=1) as world:
        yield world


def in_robot_frame(world, name: str) -> np.ndarray:
    return world.true_pose().to_frame(np.array([world.true_position(name)]))[0]


def drive_to_cup(world, name: str) -> None:
    x, y, _ = world.true_position(name)
    world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))


@pytest.mark.parametrize(
    ("offset", "success"), [(0.005, True), (0.009, True), (0.012, False), (0.03, False)]
)
def test_grasp_fails_from_an_estimate_off_by_more_than_the_tolerance(
    coffee, offset: float, success: bool
) -> None:
    drive_to_cup(coffee, "cup1")
    point = in_robot_frame(coffee, "cup1") + [
        offset / math.sqrt(2),
        offset / math.sqrt(2),
        0,
    ]
    assert coffee.apply(Grasp(tuple(point))).success is success


def test_a_grasp_at_a_stale_estimate_fails_after_the_cup_was_moved(coffee) -> None:
    drive_to_cup(coffee, "cup1")
    stale = in_robot_frame(coffee, "cup1")
    x, y, _ = coffee.true_position("cup1")
    coffee.apply(UserMoveObject("cup1", x + 0.05, y))
    assert not coffee.apply(Grasp(tuple(stale))).success


@pytest.fixture()
def oracle_coffee():
    with make_world("coffee", seed=1, detector="oracle") as world:
        yield world


def test_the_head_camera_is_too_coarse_and_the_hand_camera_fine_enough(
    oracle_coffee,
) -> None:
    # The oracle's head camera: the visible centroid, uncorrected.
    coffee = oracle_coffee
    drive_to_cup(coffee, "cup1")
    truth = in_robot_frame(coffee, "cup1")
    head = min(
        coffee.sense(CameraRequest("cup")),
        key=lambda p: np.hypot(*(np.array(p.position[:2]) - truth[:2])),
    )
    # The visible centroid sits on the near side of the cup: a few cm short.
    assert np.hypot(*(np.array(head.position[:2]) - truth[:2])) > 0.01
    (fine,) = coffee.sense(HandCameraRequest("cup", head.position))
    assert np.hypot(*(np.array(fine.position[:2]) - truth[:2])) < 0.008
    assert coffee.counters.hand_camera == {"cup": 1}
    assert fine.technique is Technique.STEREO and fine.sensor == "hand_camera"
    assert coffee.apply(Grasp(fine.position)).success


def test_the_pixel_hand_camera_is_fine_enough_to_grasp() -> None:
    coffee = make_world("coffee", seed=1, detector="pixels")
    drive_to_cup(coffee, "cup1")
    truth = in_robot_frame(coffee, "cup1")
    head = min(
        coffee.sense(CameraRequest("cup")),
        key=lambda p: np.hypot(*(np.array(p.position[:2]) - truth[:2])),
    )
    (fine,) = coffee.sense(HandCameraRequest("cup", head.position))
    assert np.hypot(*(np.array(fine.position[:2]) - truth[:2])) < 0.008
    assert coffee.apply(Grasp(fine.position)).success
    coffee.close()


def test_a_held_object_moves_with_the_robot_and_is_placed_on_a_surface(coffee) -> None:
    drive_to_cup(coffee, "cup2")
    assert coffee.apply(Grasp(tuple(in_robot_frame(coffee, "cup2")))).success
    assert not coffee.apply(Grasp((0.3, 0.0, 0.8))).success  # hand is full
    belief = coffee.pose_belief()
    coffee.apply(MoveTo(belief.compose(Pose2D(0.0, 0.0, 0.3))))
    held = in_robot_frame(coffee, "cup2")
    assert np.allclose(held[:2], (0.35, 0.0), atol=1e-6)  # rides in the hand
    coffee.apply(MoveTo(belief))
    result = coffee.apply(Place((0.45, 0.1, 0.8)))
    assert result.success, result.message
    assert coffee.true_position("cup2")[2] == pytest.approx(0.72 + 0.05)


def test_placing_over_nothing_fails_and_keeps_the_object(coffee) -> None:
    drive_to_cup(coffee, "cup1")
    assert coffee.apply(Grasp(tuple(in_robot_frame(coffee, "cup1")))).success
    coffee.apply(MoveTo(Pose2D(-0.2, 0.0, math.pi)))
    # Facing away from the table, beyond the edge of the floor patch (x < -0.7).
    result = coffee.apply(Place((0.95, 0.0, 0.5)))
    assert not result.success and "surface" in result.message
    assert "beyond the arm's reach" in coffee.apply(Place((5.0, 0.0, 0.5))).message
    assert np.allclose(in_robot_frame(coffee, "cup1")[:2], (0.35, 0.0), atol=1e-6)


def test_the_belief_drifts_from_the_truth_when_moving(coffee) -> None:
    target = Pose2D(0.4, 0.3, 0.5)
    coffee.apply(MoveTo(target))
    assert coffee.pose_belief() == target
    truth = coffee.true_pose()
    assert (truth.x, truth.y) != (target.x, target.y)
    assert math.hypot(truth.x - target.x, truth.y - target.y) < 0.1


def test_a_pose_with_nan_fails_before_anything_moves() -> None:
    with pytest.raises(ValueError, match="finite"):
        MoveTo(Pose2D(float("nan"), 0.0, 0.0))
    with pytest.raises(ValueError, match="grasp point"):
        Grasp((0.0, float("nan"), 0.0))


@pytest.mark.parametrize(
    "make",
    [
        lambda: MotionNoise(trans_sd_per_m=-0.1),
        lambda: ArmConfig(tolerance=0.0),
        lambda: RobotConfig(nose=NoseConfig(noise_sd=-1.0)),
        lambda: RobotConfig(camera_pitch_deg=120.0),
        lambda: RobotConfig(speed=0.0),
        lambda: RobotConfig(camera_height=float("nan")),
    ],
)
def test_invalid_robot_parameters_are_rejected(make) -> None:
    with pytest.raises(ValueError):
        make()


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3), st.integers(0, 1000))
def test_noise_free_motion_reaches_the_target(
    x: float, y: float, yaw: float, seed: int
):
    start = Pose2D(1.0, -2.0, 0.4)
    truth, belief = move(
        start,
        start,
        Pose2D(x, y, yaw),
        MotionNoise(0, 0, 0),
        np.random.default_rng(seed),
    )
    assert belief == Pose2D(x, y, yaw)
    assert math.isclose(truth.x, x, abs_tol=1e-9) and math.isclose(
        truth.y, y, abs_tol=1e-9
    )


@given(st.floats(0.0, 0.05), st.floats(0.0, 2 * math.pi))
def test_grasp_tolerance_is_a_horizontal_radius(r: float, theta: float) -> None:
    # On the rim itself, r cos(theta) and r sin(theta) round to a radius a hair either side.
    assume(abs(r - 0.01) > 1e-12)
    gripper = np.array([r * math.cos(theta), r * math.sin(theta), 0.0])
    assert grasp_reaches(gripper, np.zeros(3), 0.1, 0.01) is (r <= 0.01)
