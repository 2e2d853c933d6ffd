"""The world contract: commands in, percepts out, one protocol for every world."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Protocol, runtime_checkable

from worlds.geometry import Pose2D, check_finite_point
from worlds.percepts import Percept


@dataclass(frozen=True, slots=True)
class MoveTo:
    """Drive the base to a pose given in the robot's *believed* world frame."""

    target: Pose2D


@dataclass(frozen=True, slots=True)
class Grasp:
    """Close the gripper at a point in the robot frame (an anchor's estimate)."""

    point: tuple[float, float, float]

    def __post_init__(self) -> None:
        check_finite_point("grasp point", self.point)


@dataclass(frozen=True, slots=True)
class Place:
    """Put the held object down on the surface below a point in the robot frame."""

    point: tuple[float, float, float]

    def __post_init__(self) -> None:
        check_finite_point("place point", self.point)


@dataclass(frozen=True, slots=True)
class Wait:
    """Let world time pass (scripted movers such as cars advance).

    Raises:
        ValueError: If ``seconds`` is negative or not finite.
    """

    seconds: float

    def __post_init__(self) -> None:
        if not math.isfinite(self.seconds) or self.seconds < 0.0:
            raise ValueError(f"Wait needs seconds >= 0, got {self.seconds}")


@dataclass(frozen=True, slots=True)
class UserMoveRobot:
    """The scripted user pushes the robot to a named station (it notices, roughly)."""

    station: str


@dataclass(frozen=True, slots=True)
class UserMoveObject:
    """The scripted user moves an object unseen by the robot (world coordinates)."""

    name: str
    x: float
    y: float

    def __post_init__(self) -> None:
        check_finite_point("object target", (self.x, self.y))


@dataclass(frozen=True, slots=True)
class UserSwapObjects:
    """A person exchanges the places of two objects unseen by the robot."""

    first: str
    second: str

    def __post_init__(self) -> None:
        if self.first == self.second:
            raise ValueError(f"a swap needs two objects, got {self.first!r} twice")


@dataclass(frozen=True, slots=True)
class UserRemoveObject:
    """A person takes an object out of the scene unseen by the robot."""

    name: str


@dataclass(frozen=True, slots=True)
class OperateHolder:
    """Open or close the book on the book holder (library only)."""

    open: bool


@dataclass(frozen=True, slots=True)
class CatalogueBook:
    """The user catalogues the open book on the book holder (library only)."""


@dataclass(frozen=True, slots=True)
class ReplaceCart:
    """The finished book cart leaves; a new one with new books takes its place.

    The new cart stands roughly where the old one stood, put there unseen by the
    robot (library only).
    """


Command = (
    MoveTo
    | Grasp
    | Place
    | Wait
    | UserMoveRobot
    | UserMoveObject
    | UserSwapObjects
    | UserRemoveObject
    | OperateHolder
    | CatalogueBook
    | ReplaceCart
)


@dataclass(frozen=True, slots=True)
class CameraRequest:
    """Acquire one image with the head camera and run the ``category`` detector."""

    category: str


@dataclass(frozen=True, slots=True)
class HandCameraRequest:
    """Look down from above a robot-frame point with the hand camera."""

    category: str
    point: tuple[float, float, float]

    def __post_init__(self) -> None:
        check_finite_point("hand camera point", self.point)


@dataclass(frozen=True, slots=True)
class NoseRequest:
    """Take one electronic-nose reading."""


SenseRequest = CameraRequest | HandCameraRequest | NoseRequest


@dataclass(frozen=True, slots=True)
class CommandResult:
    """Whether a command did what it was asked, and why not."""

    success: bool
    message: str = ""


@dataclass(slots=True)
class AcquisitionCounter:
    """Sensor acquisitions per requested object class (machine-vision operations).

    ``failed`` counts the head-camera acquisitions (already in ``camera``) that
    failed and returned nothing (``CameraConfig.failure_probability``).
    """

    camera: Counter[str] = field(default_factory=Counter)
    hand_camera: Counter[str] = field(default_factory=Counter)
    nose: int = 0
    failed: Counter[str] = field(default_factory=Counter)

    def total_vision(self) -> int:
        """Return all camera acquisitions, head and hand."""
        return sum(self.camera.values()) + sum(self.hand_camera.values())


@runtime_checkable
class World(Protocol):
    """What the executor may do with a world; every registered world implements it."""

    name: str
    counters: AcquisitionCounter

    def reset(self, seed: int) -> None:
        """Rebuild the scene for ``seed`` and zero the counters."""

    def apply(self, command: Command) -> CommandResult:
        """Carry out one command."""

    def sense(self, request: SenseRequest) -> tuple[Percept, ...]:
        """Acquire once from a sensor and return its percepts."""

    def pose_belief(self) -> Pose2D:
        """Return where the robot believes it is (not the truth)."""

    @property
    def time(self) -> float:
        """World time in seconds."""

    @property
    def categories(self) -> tuple[str, ...]:
        """Object classes the camera has detectors for."""

    def close(self) -> None:
        """Disconnect from the simulator; the world is unusable after."""

    def __enter__(self) -> World:
        """Return the world itself."""

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the world."""


@runtime_checkable
class Scenario(World, Protocol):
    """A world that also ships the symbolic side of its scenario (plain data)."""

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return type -> predicate -> ``{"attribute", "membership", "params"}``."""

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return symbol -> ``{"type": str, "predicates": frozenset[str]}``."""

    def expected_positions(self) -> dict[str, tuple[float, float]]:
        """Return the world model's prior (x, y) per symbol, world frame."""

    def pddl_files(self) -> tuple[Path, Path]:
        """Return the scenario's domain and problem files."""

    def problem_text(self) -> str:
        """Return the PDDL problem the scenario's task states (for its parameters)."""
