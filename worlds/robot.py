"""The robot: a mobile base whose belief drifts from the truth, and a manipulator."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from worlds.camera import CameraConfig
from worlds.geometry import Pose2D, wrap_angle
from worlds.nose import NoseConfig


@dataclass(frozen=True, slots=True)
class MotionNoise:
    """Odometry error of the base: deviations grow with the commanded motion.

    Attributes:
        trans_sd_per_m: Position deviation per metre travelled (m/m).
        rot_sd_per_rad: Heading deviation per radian turned (rad/rad).
        rot_sd_per_m: Heading deviation per metre travelled (rad/m).

    Raises:
        ValueError: If a deviation is negative or not finite.
    """

    trans_sd_per_m: float = 0.02
    rot_sd_per_rad: float = 0.02
    rot_sd_per_m: float = 0.01

    def __post_init__(self) -> None:
        for value in (self.trans_sd_per_m, self.rot_sd_per_rad, self.rot_sd_per_m):
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"motion noise must be finite and >= 0, got {value}")


def move(
    truth: Pose2D,
    belief: Pose2D,
    target: Pose2D,
    noise: MotionNoise,
    rng: np.random.Generator,
) -> tuple[Pose2D, Pose2D]:
    """Execute a move planned in the believed frame on the true base.

    Args:
        truth: True pose before the move.
        belief: Believed pose before the move.
        target: Where the robot wants to be, in its believed world frame.
        noise: Odometry error model.
        rng: Source of the error.

    Returns:
        ``(truth, belief)`` after the move: the belief is the target, the truth
        is the same relative motion applied to the true pose, plus noise.

    >>> t, b = move(Pose2D(0, 0, 0), Pose2D(0, 0, 0), Pose2D(1, 0, 0),
    ...             MotionNoise(0, 0, 0), np.random.default_rng(0))
    >>> (t.x, b.x)
    (1.0, 1.0)
    """
    delta = belief.inverse().compose(target)  # d = b⁻¹ ⊕ target, in the robot frame
    dist = math.hypot(delta.x, delta.y)
    turn = abs(delta.yaw)
    sd_xy = noise.trans_sd_per_m * dist  # σ_xy = k_t |d|
    sd_yaw = (
        noise.rot_sd_per_rad * turn + noise.rot_sd_per_m * dist
    )  # σ_θ = k_r|Δθ| + k_rt|d|
    e = rng.normal(0.0, 1.0, 3)
    noisy = Pose2D(
        delta.x + sd_xy * e[0],
        delta.y + sd_xy * e[1],
        wrap_angle(delta.yaw + sd_yaw * e[2]),
    )
    return truth.compose(noisy), target  # x_true' = x_true ⊕ (d + ε)


@dataclass(frozen=True, slots=True)
class ArmConfig:
    """The manipulator abstraction.

    Attributes:
        tolerance: A grasp succeeds only if the gripper ends within this
            horizontal distance of the object's axis (m; 1 cm in the seed).
        reach: Farthest horizontal distance from the base it can reach (m).
        hand_height: Height of the eye-in-hand camera above the target (m).

    Raises:
        ValueError: If a length is not positive and finite.
    """

    tolerance: float = 0.01
    reach: float = 1.0
    hand_height: float = 0.4

    def __post_init__(self) -> None:
        for value in (self.tolerance, self.reach, self.hand_height):
            if not math.isfinite(value) or value <= 0.0:
                raise ValueError(f"arm lengths must be finite and > 0, got {value}")


def grasp_reaches(
    gripper: np.ndarray,
    centre: np.ndarray,
    half_height: float,
    tolerance: float,
) -> bool:
    """Say whether a gripper closed at ``gripper`` holds an object.

    The gripper must be within ``tolerance`` of the object's vertical axis and
    between its bottom and top.

    Args:
        gripper: Where the gripper closes (world, m).
        centre: The object's true centre (world, m).
        half_height: Half the object's height (m).
        tolerance: Allowed horizontal error (m).

    Returns:
        True when the grasp holds.

    >>> grasp_reaches(np.array([0.005, 0, 0]), np.zeros(3), 0.1, 0.01)
    True
    >>> grasp_reaches(np.array([0.02, 0, 0]), np.zeros(3), 0.1, 0.01)
    False
    """
    horizontal = math.hypot(gripper[0] - centre[0], gripper[1] - centre[1])
    return bool(horizontal <= tolerance and abs(gripper[2] - centre[2]) <= half_height)


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """The robot's sensors and actuators.

    Attributes:
        camera_height: Head camera height above the floor (m).
        camera_forward: Head camera offset ahead of the base centre (m).
        camera_pitch_deg: Head camera elevation (negative looks down).
        motion: Odometry error of the base.
        arm: The manipulator, or ``None`` (the helicopter has none).
        nose_offset: Electronic nose position in the robot frame, or ``None``.
        nose_range: The nose smells objects within this distance (m).
        nose: The nose's noise and drift parameters (:class:`worlds.nose.NoseConfig`).
        user_move_sd: Deviation of the true pose after the user moves the robot
            to a station (m, rad).
        speed: Base speed (m/s), which sets how much time a move takes.
        body: Whether the base is drawn (it shows in overview renders).

    Raises:
        ValueError: On negative noise, non-positive ranges or non-finite values.
    """

    camera_height: float = 1.2
    camera_forward: float = 0.1
    camera_pitch_deg: float = -25.0
    motion: MotionNoise = field(default_factory=MotionNoise)
    arm: ArmConfig | None = field(default_factory=ArmConfig)
    nose_offset: tuple[float, float, float] | None = (0.45, 0.0, 0.8)
    nose_range: float = 0.3
    nose: NoseConfig = field(default_factory=NoseConfig)
    user_move_sd: tuple[float, float] = (0.03, 0.03)
    speed: float = 0.5
    body: bool = True

    def __post_init__(self) -> None:
        values = (
            self.camera_height,
            self.camera_forward,
            self.camera_pitch_deg,
            self.nose_range,
            *self.user_move_sd,
            self.speed,
        )
        if not all(map(math.isfinite, values)):
            raise ValueError(f"robot parameters must be finite: {values}")
        if not -90.0 <= self.camera_pitch_deg <= 90.0:
            raise ValueError(
                f"camera_pitch_deg must be in [-90, 90]: {self.camera_pitch_deg}"
            )
        if self.nose_range <= 0.0 or self.speed <= 0.0:
            raise ValueError("nose_range and speed must be > 0")
        if min(self.user_move_sd) < 0.0:
            raise ValueError("noise deviations must be >= 0")


#: The eye-in-hand camera: small image, short range, looking straight down.
HAND_CAMERA = CameraConfig(
    top_surface=0.01,
    width=96,
    height=72,
    fov_deg=60.0,
    near=0.02,
    far=3.0,
    min_pixels=8,
)
