"""Simulated worlds (pybullet scenarios) and their sensors; scenarios ship PDDL."""

from worlds.camera import CameraConfig
from worlds.check import WorldCheckError, check_world
from worlds.contract import (
    AcquisitionCounter,
    CameraRequest,
    CatalogueBook,
    Command,
    CommandResult,
    Grasp,
    HandCameraRequest,
    MoveTo,
    NoseRequest,
    OperateHolder,
    Place,
    ReplaceCart,
    Scenario,
    SenseRequest,
    UserMoveObject,
    UserMoveRobot,
    Wait,
    World,
)
from worlds.custom import CustomWorld
from worlds.faults import SensorFaults
from worlds.geometry import Pose2D
from worlds.layout import LaidOutWorld, Layout, Placed, Scenery
from worlds.noise import NOISE, NoiseModel
from worlds.percepts import Percept, Technique
from worlds.registry import WORLDS, make_world
from worlds.render import render
from worlds.robot import ArmConfig, MotionNoise, RobotConfig

__all__ = [
    "NOISE",
    "WORLDS",
    "AcquisitionCounter",
    "ArmConfig",
    "CameraConfig",
    "CameraRequest",
    "CatalogueBook",
    "Command",
    "CommandResult",
    "CustomWorld",
    "Grasp",
    "HandCameraRequest",
    "LaidOutWorld",
    "Layout",
    "MotionNoise",
    "MoveTo",
    "NoiseModel",
    "NoseRequest",
    "OperateHolder",
    "Percept",
    "Place",
    "Placed",
    "ReplaceCart",
    "Pose2D",
    "RobotConfig",
    "Scenario",
    "Scenery",
    "SenseRequest",
    "SensorFaults",
    "Technique",
    "UserMoveObject",
    "UserMoveRobot",
    "Wait",
    "World",
    "WorldCheckError",
    "check_world",
    "make_world",
    "render",
]
