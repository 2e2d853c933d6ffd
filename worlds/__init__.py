"""Simulated worlds (pybullet scenarios) and their sensors; scenarios ship PDDL.

The names below are loaded on first use (``worlds.make_world`` imports the
simulator then), so a light module such as :mod:`worlds.knobs` is read without
loading pybullet or numpy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "CameraConfig": "worlds.camera",
    "CapturedFrame": "worlds.capture",
    "FrameSink": "worlds.capture",
    "WorldCheckError": "worlds.check",
    "check_world": "worlds.check",
    "AcquisitionCounter": "worlds.contract",
    "CameraRequest": "worlds.contract",
    "CatalogueBook": "worlds.contract",
    "Command": "worlds.contract",
    "CommandResult": "worlds.contract",
    "Grasp": "worlds.contract",
    "HandCameraRequest": "worlds.contract",
    "MoveTo": "worlds.contract",
    "NoseRequest": "worlds.contract",
    "OperateHolder": "worlds.contract",
    "Place": "worlds.contract",
    "ReplaceCart": "worlds.contract",
    "Scenario": "worlds.contract",
    "SenseRequest": "worlds.contract",
    "UserMoveObject": "worlds.contract",
    "UserMoveRobot": "worlds.contract",
    "UserRemoveObject": "worlds.contract",
    "UserSwapObjects": "worlds.contract",
    "Wait": "worlds.contract",
    "World": "worlds.contract",
    "CustomWorld": "worlds.custom",
    "Disturbance": "worlds.disturbances",
    "Faults": "worlds.faults",
    "Pose2D": "worlds.geometry",
    "LaidOutWorld": "worlds.layout",
    "Layout": "worlds.layout",
    "Placed": "worlds.layout",
    "Scenery": "worlds.layout",
    "NOISE": "worlds.noise",
    "NoiseModel": "worlds.noise",
    "Percept": "worlds.percepts",
    "RobotPoint": "worlds.percepts",
    "Technique": "worlds.percepts",
    "WORLDS": "worlds.registry",
    "make_world": "worlds.registry",
    "render": "worlds.render",
    "ArmConfig": "worlds.robot",
    "MotionNoise": "worlds.robot",
    "RobotConfig": "worlds.robot",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Return a public name (importing its module), or a submodule."""
    module = _EXPORTS.get(name)
    if module is None:
        try:
            return importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as error:
            if error.name != f"{__name__}.{name}":
                raise
            raise AttributeError(
                f"module {__name__!r} has no attribute {name!r}"
            ) from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """Return the public names."""
    return __all__


if TYPE_CHECKING:  # the names for type checkers (re-exported as X as X)
    from worlds.camera import CameraConfig as CameraConfig
    from worlds.capture import CapturedFrame as CapturedFrame
    from worlds.capture import FrameSink as FrameSink
    from worlds.check import WorldCheckError as WorldCheckError
    from worlds.check import check_world as check_world
    from worlds.contract import AcquisitionCounter as AcquisitionCounter
    from worlds.contract import CameraRequest as CameraRequest
    from worlds.contract import CatalogueBook as CatalogueBook
    from worlds.contract import Command as Command
    from worlds.contract import CommandResult as CommandResult
    from worlds.contract import Grasp as Grasp
    from worlds.contract import HandCameraRequest as HandCameraRequest
    from worlds.contract import MoveTo as MoveTo
    from worlds.contract import NoseRequest as NoseRequest
    from worlds.contract import OperateHolder as OperateHolder
    from worlds.contract import Place as Place
    from worlds.contract import ReplaceCart as ReplaceCart
    from worlds.contract import Scenario as Scenario
    from worlds.contract import SenseRequest as SenseRequest
    from worlds.contract import UserMoveObject as UserMoveObject
    from worlds.contract import UserMoveRobot as UserMoveRobot
    from worlds.contract import UserRemoveObject as UserRemoveObject
    from worlds.contract import UserSwapObjects as UserSwapObjects
    from worlds.contract import Wait as Wait
    from worlds.contract import World as World
    from worlds.custom import CustomWorld as CustomWorld
    from worlds.disturbances import Disturbance as Disturbance
    from worlds.faults import Faults as Faults
    from worlds.geometry import Pose2D as Pose2D
    from worlds.layout import LaidOutWorld as LaidOutWorld
    from worlds.layout import Layout as Layout
    from worlds.layout import Placed as Placed
    from worlds.layout import Scenery as Scenery
    from worlds.noise import NOISE as NOISE
    from worlds.noise import NoiseModel as NoiseModel
    from worlds.percepts import Percept as Percept
    from worlds.percepts import RobotPoint as RobotPoint
    from worlds.percepts import Technique as Technique
    from worlds.registry import WORLDS as WORLDS
    from worlds.registry import make_world as make_world
    from worlds.render import render as render
    from worlds.robot import ArmConfig as ArmConfig
    from worlds.robot import MotionNoise as MotionNoise
    from worlds.robot import RobotConfig as RobotConfig
