"""A scripted world double: the world port without a simulator, for unit tests.

Objects are plain records (class, position, measured attributes, an optional label
and odour); the camera reports every visible object of the requested class within
its field of view, the label only from close by, the nose only near a source.
Measurements are exact unless a seeded ``rng`` and ``noise`` are given. Tests script
failures (``fail_commands``), objects the camera misses (``hidden``) and unseen moves
(:meth:`ScriptedWorld.move_object`). Like the real worlds, percepts carry no
identity: the double knows which object is which, its percepts do not say.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

import worlds


@dataclass(frozen=True, slots=True)
class ScriptedObject:
    """One object of the double.

    Attributes:
        name: The object's name (the double's, never reported).
        category: The detector class that sees it.
        position: World position (x, y, z).
        attributes: Measured attributes the camera reports (hue, size, ...).
        label: True/False for a readable label, None if it has no label feature.
        odour: Nose channels it emits, or None.
        graspable: Whether the gripper can take it.
    """

    name: str
    category: str
    position: tuple[float, float, float]
    attributes: Mapping[str, float] = field(default_factory=dict)
    label: bool | None = None
    odour: tuple[float, ...] | None = None
    graspable: bool = False

    def __post_init__(self) -> None:
        if not self.name or not self.category:
            raise ValueError("a scripted object needs a name and a category")
        if len(self.position) != 3 or not all(map(math.isfinite, self.position)):
            raise ValueError(f"{self.name}: position must be 3 finite numbers")
        object.__setattr__(self, "position", tuple(float(v) for v in self.position))
        object.__setattr__(self, "attributes", MappingProxyType(dict(self.attributes)))


class ScriptedWorld:
    """The world port over scripted objects; odometry is exact.

    Args:
        objects: The objects.
        fov_deg: Horizontal field of view of the head camera.
        camera_range: Distance (m) within which the head camera sees objects.
        label_range: Distance (m) within which labels are read.
        nose_offset: Nose position in the robot frame.
        nose_range: Distance (m) within which the nose smells a source.
        speed: Base speed (m/s), for the clock.
        fail_commands: Command number (0-based, over ``apply`` calls) -> failure
            message.
        hidden: Names of objects the camera does not see.
        rng: Random generator for measurement noise (with ``noise``).
        noise: Standard deviation (m) of position noise.
        stations: Station name -> pose the user can push the robot to
            (:class:`worlds.UserMoveRobot`; exact, like the double's odometry).
        fail_acquisitions: Numbers (0-based, over head-camera acquisitions) of
            acquisitions that fail: counted, and return nothing.

    Raises:
        ValueError: On duplicate object names or bad parameters.
    """

    def __init__(
        self,
        objects: Iterable[ScriptedObject],
        *,
        fov_deg: float = 60.0,
        camera_range: float = math.inf,
        label_range: float = 1.5,
        nose_offset: tuple[float, float, float] = (0.45, 0.0, 0.8),
        nose_range: float = 0.3,
        speed: float = 0.5,
        fail_commands: Mapping[int, str] | None = None,
        hidden: Iterable[str] = (),
        rng: np.random.Generator | None = None,
        noise: float = 0.0,
        stations: Mapping[str, worlds.Pose2D] | None = None,
        fail_acquisitions: Iterable[int] = (),
    ) -> None:
        self.objects = {o.name: o for o in objects}
        if len(self.objects) == 0:
            raise ValueError("a scripted world needs objects")
        if not 0.0 < fov_deg < 360.0 or label_range <= 0 or speed <= 0:
            raise ValueError("fov, label range and speed must be positive")
        if not camera_range > 0.0:
            raise ValueError(f"camera range must be > 0, got {camera_range}")
        if noise < 0 or (noise > 0 and rng is None):
            raise ValueError("noise needs a seeded rng and must be >= 0")
        self.fov = math.radians(fov_deg)
        self.camera_range = camera_range
        self.label_range = label_range
        self.nose_offset = nose_offset
        self.nose_range = nose_range
        self.speed = speed
        self.fail_commands = dict(fail_commands or {})
        self.hidden = set(hidden)
        self.rng = rng
        self.noise = noise
        self.stations = dict(stations or {})
        self.fail_acquisitions = frozenset(fail_acquisitions)
        self.counters = worlds.AcquisitionCounter()
        self.held: str | None = None
        self.commands: list[worlds.Command] = []
        self._pose = worlds.Pose2D(0.0, 0.0, 0.0)
        self._time = 0.0
        self._next_id = 1

    @property
    def time(self) -> float:
        """World time in seconds."""
        return self._time

    def pose_belief(self) -> worlds.Pose2D:
        """Return the robot's pose (exact in the double)."""
        return self._pose

    def move_object(self, name: str, x: float, y: float) -> None:
        """Move an object unseen by the robot."""
        obj = self.objects[name]
        self.objects[name] = _with_position(obj, (x, y, obj.position[2]))

    def apply(self, command: worlds.Command) -> worlds.CommandResult:
        """Carry out one command (or fail as scripted)."""
        number = len(self.commands)
        self.commands.append(command)
        if number in self.fail_commands:
            return worlds.CommandResult(False, self.fail_commands[number])
        if isinstance(command, worlds.MoveTo):
            t = command.believed_pose
            self._time += (
                math.hypot(t.x - self._pose.x, t.y - self._pose.y) / self.speed
            )
            self._pose = t
            return worlds.CommandResult(True)
        if isinstance(command, worlds.Wait):
            self._time += command.seconds
            return worlds.CommandResult(True)
        if isinstance(command, worlds.Grasp):
            return self._grasp(command.robot_point)
        if isinstance(command, worlds.Place):
            return self._place(command.robot_point)
        if (
            isinstance(command, worlds.UserMoveRobot)
            and command.station in self.stations
        ):
            t = self.stations[command.station]
            self._time += (
                math.hypot(t.x - self._pose.x, t.y - self._pose.y) / self.speed
            )
            self._pose = t
            return worlds.CommandResult(True, f"moved to {command.station}")
        return worlds.CommandResult(
            False, f"the double cannot {type(command).__name__}"
        )

    def _world_point(self, point: tuple[float, float, float]) -> np.ndarray:
        return self._pose.from_frame(np.array([point], dtype=float))[0]

    def _grasp(self, point: tuple[float, float, float]) -> worlds.CommandResult:
        if self.held is not None:
            return worlds.CommandResult(False, "the gripper is already holding")
        p = self._world_point(point)
        for obj in self.objects.values():
            near = math.hypot(p[0] - obj.position[0], p[1] - obj.position[1]) <= 0.01
            if obj.graspable and near:
                self.held = obj.name
                return worlds.CommandResult(True)
        return worlds.CommandResult(False, "the gripper closed on nothing")

    def _place(self, point: tuple[float, float, float]) -> worlds.CommandResult:
        if self.held is None:
            return worlds.CommandResult(False, "the gripper is empty")
        p = self._world_point(point)
        self.move_object(self.held, float(p[0]), float(p[1]))
        self.held = None
        return worlds.CommandResult(True)

    def sense(self, request: worlds.SenseRequest) -> tuple[worlds.Percept, ...]:
        """Acquire once from the camera, the hand camera or the nose."""
        if isinstance(request, worlds.CameraRequest):
            number = sum(self.counters.camera.values())
            self.counters.camera[request.category] += 1
            if number in self.fail_acquisitions:
                self.counters.failed[request.category] += 1
                return ()
            return tuple(self._camera(request.category))
        if isinstance(request, worlds.HandCameraRequest):
            self.counters.hand_camera[request.category] += 1
            return tuple(self._hand(request))
        if isinstance(request, worlds.NoseRequest):
            self.counters.nose += 1
            return (self._nose(),)
        raise TypeError(f"unknown sense request {request!r}")

    def _measure(self, world_point: tuple[float, float, float]) -> tuple[float, ...]:
        rel = self._pose.to_frame(np.array([world_point], dtype=float))[0]
        if self.noise > 0 and self.rng is not None:
            rel = rel + self.rng.normal(0.0, self.noise, 3)
        return tuple(float(v) for v in rel)

    def _percept(
        self, sensor: str, category: str, attributes: dict[str, float], position
    ) -> worlds.Percept:
        var = max(self.noise, 0.01) ** 2
        percept = worlds.Percept(
            percept_id=self._next_id,
            sensor=sensor,
            timestamp=self._time,
            technique=worlds.Technique.COLOUR_SEGMENTATION,
            category=category,
            attributes=attributes,
            position=position,
            position_cov=((var, 0.0, 0.0), (0.0, var, 0.0), (0.0, 0.0, var)),
            shape="compact",
        )
        self._next_id += 1
        return percept

    def _camera(self, category: str) -> list[worlds.Percept]:
        out = []
        for obj in self.objects.values():
            if obj.category != category or obj.name in self.hidden:
                continue
            if obj.name == self.held:
                continue
            rel = self._measure(obj.position)
            if abs(math.atan2(rel[1], rel[0])) > self.fov / 2 or rel[0] <= 0:
                continue
            distance = math.hypot(rel[0], rel[1])
            if distance > self.camera_range:
                continue
            attributes = {**obj.attributes, "distance": distance}
            if obj.label is not None and distance <= self.label_range:
                attributes["label"] = 1.0 if obj.label else 0.0
            out.append(self._percept("camera", category, attributes, rel))
        return out

    def _hand(self, request: worlds.HandCameraRequest) -> list[worlds.Percept]:
        centre = self._world_point(request.robot_point)
        out = []
        for obj in self.objects.values():
            if obj.category != request.category or obj.name == self.held:
                continue
            if math.hypot(*(centre[:2] - np.array(obj.position[:2]))) > 0.2:
                continue
            rel = self._pose.to_frame(np.array([obj.position], dtype=float))[0]
            attributes = dict(obj.attributes)
            out.append(
                self._percept(
                    "hand_camera", request.category, attributes, tuple(map(float, rel))
                )
            )
        return out

    def _nose(self) -> worlds.Percept:
        nose = self._world_point(self.nose_offset)
        reading = np.zeros(4)
        for obj in self.objects.values():
            if obj.odour is None:
                continue
            if np.linalg.norm(nose - np.array(obj.position)) <= self.nose_range:
                reading = reading + np.asarray(obj.odour, dtype=float)
        attributes = {f"odour_{i}": float(v) for i, v in enumerate(reading)}
        return self._percept("nose", "odour", attributes, tuple(self.nose_offset))


def _with_position(
    obj: ScriptedObject, position: tuple[float, float, float]
) -> ScriptedObject:
    return ScriptedObject(
        obj.name,
        obj.category,
        position,
        obj.attributes,
        obj.label,
        obj.odour,
        obj.graspable,
    )
