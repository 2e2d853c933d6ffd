"""The world contract: commands in, percepts out, one protocol for every world.

Three frames, each named where it is used:

* the **robot frame** (:data:`RobotPoint`): x ahead, y to the left, z up from
  the floor below the base's centre. Percepts' positions, and the points the
  arm and the hand camera take (:class:`Grasp`, :class:`Place`,
  :class:`HandCameraRequest`: ``robot_point``);
* the robot's **believed world frame**, where its odometry says it is
  (:meth:`World.pose_belief`; :class:`MoveTo`'s ``believed_pose``). The
  executor's anchors live there; ``executor.percepts.to_robot_frame(point,
  world.pose_belief())`` turns an anchor's estimate into a robot-frame point;
* the **true world frame**, the simulator's: only a person's commands
  (:class:`UserMoveObject`'s ``true_x``, ``true_y``) and evaluator-only
  truth use it.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from worlds.geometry import Pose2D, check_finite_point
from worlds.percepts import Percept, RobotPoint

if TYPE_CHECKING:
    from worlds.robot import RobotConfig


def _robot_point(name: str, point: object) -> RobotPoint:
    """Return a robot-frame point as three plain floats.

    >>> _robot_point("grasp point", (1, 0.5, 0.25))
    (1.0, 0.5, 0.25)

    Raises:
        ValueError: If it is not three finite numbers (naming ``name``).
    """
    try:
        x, y, z = (float(v) for v in point)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 3 numbers (x, y, z), got {point!r}") from None
    check_finite_point(name, (x, y, z))
    return (x, y, z)


@dataclass(frozen=True, slots=True)
class MoveTo:
    """Drive the base to a pose given in the robot's *believed* world frame."""

    believed_pose: Pose2D


@dataclass(frozen=True, slots=True)
class Grasp:
    """Close the gripper at a point in the robot frame.

    An anchor's estimate is in the believed world frame:
    ``executor.percepts.to_robot_frame(anchor.position, world.pose_belief())``.
    """

    robot_point: RobotPoint

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "robot_point", _robot_point("grasp point", self.robot_point)
        )


@dataclass(frozen=True, slots=True)
class Place:
    """Put the held object down on the surface below a point in the robot frame."""

    robot_point: RobotPoint

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "robot_point", _robot_point("place point", self.robot_point)
        )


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
    """A person moves an object unseen by the robot, to a place of the true world frame."""

    name: str
    true_x: float
    true_y: float

    def __post_init__(self) -> None:
        check_finite_point("object target", (self.true_x, self.true_y))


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
    """Look down with the hand camera from above a point in the robot frame."""

    category: str
    robot_point: RobotPoint

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "robot_point", _robot_point("hand camera point", self.robot_point)
        )


@dataclass(frozen=True, slots=True)
class NoseRequest:
    """Take one electronic-nose reading."""


SenseRequest = CameraRequest | HandCameraRequest | NoseRequest


@dataclass(frozen=True, slots=True)
class CommandResult:
    """Whether a command did what it was asked, and why not.

    Attributes:
        success: Whether it did.
        message: Why not (or what happened).
        observation: What the robot's own sensors saw of the outcome, if
            anything: after a grasp, the gripper camera's percept of what is
            in the hand (colour and size, measured from pixels), so a skill
            can check what it closed on.
    """

    success: bool
    message: str = ""
    observation: Percept | None = None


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
        """Acquire once from a sensor and return its percepts (robot frame)."""

    def pose_belief(self) -> Pose2D:
        """Return where the robot believes it is (not the truth): the believed world frame."""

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
    """A world that also ships the symbolic side of its scenario (plain data).

    It publishes its robot's spec (``robot_config``: the arm's reach, the
    base's odometry error, the sensors' placement): what the robot knows of
    itself, no truth about the world.
    """

    robot_config: RobotConfig

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return type -> predicate -> ``{"attribute", "membership", "params"}``."""

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return symbol -> ``{"type": str, "predicates": frozenset[str]}``."""

    def expected_positions(self) -> Mapping[str, object]:
        """Return the world model's prior per symbol, believed world frame.

        Each is an (x, y), or ``((x, y), sigma)`` for a prior wider or narrower
        than the executor's default.

        The robot starts where it believes it is, so at the start this is the
        true world frame too.
        """

    def pddl_files(self) -> tuple[Path, Path]:
        """Return the scenario's domain and problem files."""

    def problem_text(self) -> str:
        """Return the PDDL problem the scenario's task states (for its parameters)."""
