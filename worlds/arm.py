"""The robot's arm on the true scene: where a robot-frame point is, grasp, place.

A grasp holds the first graspable object whose vertical axis is within the arm's
tolerance of the gripper, between its bottom and top (:func:`worlds.robot.grasp_reaches`);
a place puts the held object on the surface a ray finds below the point, or fails
when there is none (a book let go beyond a shelf's end).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np

from worlds.bullet import pybullet as p
from worlds.contract import CommandResult, Grasp, Place
from worlds.geometry import Pose2D
from worlds.percepts import Percept
from worlds.robot import RobotConfig, grasp_reaches


class ArmScene(Protocol):
    """What the arm needs of its world (:class:`worlds.world.BulletWorld`)."""

    robot_config: RobotConfig

    @property
    def _objects(self) -> Mapping[str, Any]:
        """Return every object's runtime state by name."""

    _surfaces: list[int]

    @property
    def client(self) -> int:
        """Return the pybullet client."""

    def true_pose(self) -> Pose2D:
        """Return the robot's true pose."""

    def _held(self) -> Any:
        """Return the object held, or None."""

    def _arm_point(self, point: tuple[float, float, float]) -> tuple[np.ndarray, str]:
        """Return a robot-frame point in the world, or why it is out of reach."""

    def _sync_robot(self) -> None:
        """Move what the robot holds with it."""

    def _in_hand(self) -> Percept | None:
        """Return the gripper camera's percept of what the hand holds."""

    def _set_object(self, obj: Any, position: np.ndarray, yaw: float) -> None:
        """Put an object at a position and heading."""


def reach_point(
    world: ArmScene, point: tuple[float, float, float]
) -> tuple[np.ndarray, str]:
    """Return a robot-frame point in the world frame, or why the arm cannot reach it.

    Returns:
        The point (world frame, true pose) and ``""``, or zeros and the reason.
    """
    arm = world.robot_config.arm
    if arm is None:
        return np.zeros(3), "this robot has no manipulator"
    distance = math.hypot(point[0], point[1])
    if distance > arm.reach:
        x, y, z = (float(v) for v in point)
        return np.zeros(3), (
            f"robot-frame point ({x:.2f}, {y:.2f}, {z:.2f}) is {distance:.2f} m "
            f"from the base, beyond the arm's reach {arm.reach} m"
        )
    return world.true_pose().from_frame(np.array([point], dtype=float))[0], ""


def grasp(world: ArmScene, command: Grasp) -> CommandResult:
    """Close the gripper at a robot-frame point; hold what it reaches."""
    gripper, why = world._arm_point(command.robot_point)
    if why:
        return CommandResult(False, why)
    if world._held() is not None:
        return CommandResult(False, "the gripper is already holding an object")
    arm = world.robot_config.arm
    assert arm is not None
    for obj in world._objects.values():
        if obj.spec.graspable and grasp_reaches(
            gripper,
            obj.position,
            obj.spec.half_extents[2] + arm.tolerance,
            arm.tolerance,
        ):
            if obj.open:
                return CommandResult(False, "the book is open on the holder")
            obj.held = True
            world._sync_robot()
            # What the gripper camera sees in the hand: what it closed on.
            return CommandResult(True, observation=world._in_hand())
    return CommandResult(False, "the gripper closed on nothing")


def place(world: ArmScene, command: Place) -> CommandResult:
    """Put the held object on the surface below a robot-frame point."""
    held = world._held()
    if held is None:
        return CommandResult(False, "the gripper is empty")
    point, why = world._arm_point(command.robot_point)
    if why:
        return CommandResult(False, why)
    # Park the held object out of the way so the ray sees what lies below.
    world._set_object(held, np.array([0.0, 0.0, -50.0]), held.yaw)
    hit = p.rayTest(
        (point[0], point[1], point[2] + 0.3),
        (point[0], point[1], -1.0),
        physicsClientId=world.client,
    )[0]
    surfaces = {o.body for o in world._objects.values() if o.spec.surface}
    if hit[0] not in surfaces | set(world._surfaces):
        world._sync_robot()
        return CommandResult(False, "there is no surface below the place point")
    held.held = False
    z = hit[3][2] + held.spec.half_extents[2]
    world._set_object(held, np.array([point[0], point[1], z]), world.true_pose().yaw)
    return CommandResult(True)
