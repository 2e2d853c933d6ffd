"""The pybullet world every scenario builds on: scene, robot, sensors, commands."""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, get_args

import numpy as np

from worlds import arm, disturbances
from worlds.bullet import pybullet as p
from worlds.camera import CameraConfig
from worlds.camera_sensing import CameraSensing
from worlds.capture import FrameSink
from worlds.connection import connect
from worlds.contract import (
    AcquisitionCounter,
    CameraRequest,
    Command,
    CommandResult,
    Grasp,
    HandCameraRequest,
    MoveTo,
    NoseRequest,
    Place,
    SenseRequest,
    UserMoveObject,
    UserMoveRobot,
    UserRemoveObject,
    UserSwapObjects,
    Wait,
)
from worlds.detectors import DETECTORS, pixel_detector_for
from worlds.disturbances import STREAM, Disturbance, Person, look_alikes
from worlds.faults import Faults
from worlds.geometry import Pose2D
from worlds.nose import concentrations, draw_drift, nose_percept, odour_reading
from worlds.percepts import Percept
from worlds.pixel_detector import PixelDetector
from worlds.robot import RobotConfig, move
from worlds.scene import ObjectSpec, add_static, place_label, spawn


@dataclass(slots=True)
class _Object:
    """Runtime state of one object (mutable; the spec is frozen)."""

    spec: ObjectSpec
    body: int
    label: int | None
    position: np.ndarray
    yaw: float
    held: bool = False
    open: bool = False


class BulletWorld(CameraSensing):
    """A pybullet scene with one robot; scenarios override :meth:`_build`.

    Args:
        seed: Seed of the first :meth:`reset`.
        camera: The head camera.
        robot: The robot's sensors and actuators.
        gui: Open a window if a display exists (otherwise warn, run headless).
        frame_sink: Given every camera image taken (:mod:`worlds.capture`), or None.
        faults: Noise scale and detector fault rates (default: none), applied
            to ``camera`` and ``robot`` (see :mod:`worlds.faults`).
        detector: ``pixels`` (regions, classes, labels and covariances from the
            colour and depth pixels, :mod:`worlds.pixel_detector`) or
            ``oracle`` (the renderer's id buffer and the true classes,
            :mod:`worlds.oracle`); None: the world's :attr:`default_detector`.

    Raises:
        ValueError: On an unknown detector, or ``pixels`` in a world that has
            no trained pixel detector.
    """

    name = "base"
    #: The detector a world uses unless told otherwise. The pixel detector
    #: needs a classifier and calibration trained on the world's scenes, so a
    #: world runs the oracle unless it says ``pixels`` (the scenario worlds do).
    default_detector = "oracle"

    #: Seconds of world time over which disturbances fall due (about a run).
    disturbance_horizon = 5.0

    def __init__(
        self,
        *,
        seed: int = 0,
        camera: CameraConfig | None = None,
        robot: RobotConfig | None = None,
        gui: bool = False,
        faults: Faults | None = None,
        frame_sink: FrameSink | None = None,
        detector: str | None = None,
    ) -> None:
        self.frame_sink = frame_sink
        self.detector = detector or self.default_detector
        if self.detector not in DETECTORS:
            raise ValueError(
                f"unknown detector {self.detector!r}; choose from {', '.join(DETECTORS)}"
            )
        self._pixels: PixelDetector | None = None
        if faults is not None and not isinstance(faults, Faults):
            raise ValueError(f"faults must be a Faults, got {faults!r}")
        self.faults = faults or Faults()
        self.camera_config = self.faults.camera(camera or self.default_camera())
        self.robot_config = self.faults.robot(robot or self.default_robot())
        self.counters = AcquisitionCounter()
        self.stations: dict[str, Pose2D] = {}
        self._objects: dict[str, _Object] = {}
        self._client: int | None = connect(gui)
        try:
            self.reset(seed)
        except BaseException:
            self.close()  # do not leak the client when the first reset fails
            raise

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return the robot this scenario uses unless told otherwise."""
        return RobotConfig()

    @classmethod
    def default_camera(cls) -> CameraConfig:
        """Return the head camera this scenario uses unless told otherwise."""
        return CameraConfig()

    def _build(self, rng: np.random.Generator) -> Pose2D:
        """Create the scene's objects and return the robot's start pose."""
        raise NotImplementedError

    def _advance(self, seconds: float) -> None:
        """Move scripted things along by ``seconds`` (nothing moves by default)."""

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the eye and target of the overview render (world frame)."""
        return np.array([-2.0, -2.0, 3.5]), np.array([1.5, 0.0, 0.3])

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return the predicate grounding table: type -> predicate -> entry.

        An entry is ``{"attribute": ..., "membership": ..., "params": ...}``
        (plain data; the anchoring package interprets it).
        """
        return {}

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return the symbolic description of each PDDL object.

        Returns:
            symbol -> ``{"type": str, "predicates": frozenset[str]}``.
        """
        return {}

    def expected_positions(self) -> Mapping[str, object]:
        """Return the world model's prior per object (world frame; see the contract)."""
        return {}

    def pddl_files(self) -> tuple[Path, Path]:
        """Return the scenario's ``domain.pddl`` and ``problem.pddl``.

        Raises:
            FileNotFoundError: If the scenario ships no PDDL (yet), naming the path.
        """
        folder = Path(inspect.getfile(type(self))).parent
        files = (folder / "domain.pddl", folder / "problem.pddl")
        for path in files:
            if not path.is_file():
                raise FileNotFoundError(f"world {self.name!r} has no {path}")
        return files

    def problem_text(self) -> str:
        """Return the text of the scenario's problem file (see :meth:`pddl_files`).

        Worlds whose problem depends on their parameters (the library's number of
        books) generate it instead.
        """
        return self.pddl_files()[1].read_text(encoding="utf-8")

    @property
    def client(self) -> int:
        """Return the pybullet client id (raises once closed)."""
        if self._client is None:
            raise RuntimeError(f"world {self.name!r} is closed")
        return self._client

    @property
    def time(self) -> float:
        """World time in seconds."""
        return self._time

    @property
    def categories(self) -> tuple[str, ...]:
        """Object classes the head camera has detectors for."""
        if self._pixels is not None:
            return self._pixels.categories
        return tuple(sorted({o.spec.category for o in self._objects.values()}))

    def reset(self, seed: int) -> None:
        """Rebuild the scene for ``seed``, zero the counters and the clock.

        Raises:
            ValueError: If ``seed`` is negative.
        """
        if (
            isinstance(seed, bool)
            or not isinstance(seed, (int, np.integer))
            or seed < 0
        ):
            raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
        client = self.client
        p.resetSimulation(physicsClientId=client)
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        # Failures have their own stream: which acquisitions fail does not
        # depend on the noise drawn, and a zero failure rate draws nothing.
        self._failure_rng = np.random.default_rng((seed, 0xFA11))
        # The nose has its own stream too: its sensor unit (drift state) and its
        # noise leave the other sensors' draws as they were.
        self._nose_rng = np.random.default_rng((seed, 0x0D0))
        self._nose_drift = draw_drift(self.robot_config.nose, self._nose_rng)
        self._fault_rng = np.random.default_rng((seed, 0xFA17))  # detector faults
        f = self.faults
        self._person = Person(
            f.disturb,
            f.disturb_rate,
            self.disturbance_horizon,
            np.random.default_rng((seed, STREAM)),
        )
        self.removed: set[str] = set()  # taken away by a person
        self._objects = {}
        self._time = 0.0
        # Ids start at a random large offset so they cannot be mistaken for body ids.
        self._next_id = int(self._rng.integers(1_000_000, 2_000_000))
        self._yaw_vars = {}
        self.counters = AcquisitionCounter()
        self._robot_body: int | None = None
        self._surfaces: list[int] = []  # static scenery things may be placed on
        start = self._build(self._rng)
        if self.detector == "pixels" and self._pixels is None:
            # The detector's configuration: the world's trained classifier and
            # calibration, and each class's technique, noise and label reader.
            self._pixels = pixel_detector_for(
                self.name, [o.spec for o in self._objects.values()]
            )
        self._truth = start
        self._belief = start
        if self.robot_config.body:
            self._robot_body = p.createMultiBody(
                0.0,
                -1,
                p.createVisualShape(
                    p.GEOM_CYLINDER,
                    radius=0.22,
                    length=0.4,
                    rgbaColor=(0.3, 0.3, 0.35, 1),
                    physicsClientId=client,
                ),
                physicsClientId=client,
            )
        self._sync_robot()

    def _add(
        self, spec: ObjectSpec, position: tuple[float, float, float], yaw: float = 0.0
    ) -> None:
        if spec.name in self._objects:
            raise ValueError(f"object {spec.name!r} is already in the scene")
        body, label = spawn(self.client, spec, position, yaw)
        self._objects[spec.name] = _Object(
            spec, body, label, np.array(position, float), yaw
        )

    def _add_static(
        self,
        half_extents: tuple[float, float, float],
        position: tuple[float, float, float],
        rgba: tuple[float, float, float, float],
        yaw: float = 0.0,
    ) -> int:
        """Add scenery that no detector fires on (floor, walls, roads)."""
        return add_static(self.client, half_extents, position, rgba, yaw)

    def _set_object(self, obj: _Object, position: np.ndarray, yaw: float) -> None:
        obj.position = np.asarray(position, dtype=float)
        obj.yaw = yaw
        quat = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
        p.resetBasePositionAndOrientation(
            obj.body, obj.position.tolist(), quat, physicsClientId=self.client
        )
        if obj.label is not None:
            place_label(self.client, obj.label, obj.spec, tuple(obj.position), yaw)

    def _sync_robot(self) -> None:
        """Move the drawn base and anything held to the robot's true pose."""
        t = self._truth
        if self._robot_body is not None:
            p.resetBasePositionAndOrientation(
                self._robot_body,
                (t.x, t.y, 0.2),
                (0.0, 0.0, math.sin(t.yaw / 2), math.cos(t.yaw / 2)),
                physicsClientId=self.client,
            )
        for obj in self._objects.values():
            if obj.held:
                # Held objects ride in front of the base, above the floor.
                hold = t.from_frame(np.array([[0.35, 0.0, 0.9]]))[0]
                self._set_object(obj, hold, t.yaw)

    def pose_belief(self) -> Pose2D:
        """Return where the robot believes it is."""
        self.client  # noqa: B018 - raises once closed
        return self._belief

    def true_pose(self) -> Pose2D:
        """Return the robot's true pose (for tests and renders, not the executor)."""
        self.client  # noqa: B018 - raises once closed
        return self._truth

    def object_names(self) -> tuple[str, ...]:
        """Return the names of the scene's objects (the PDDL symbols)."""
        return tuple(self._objects)

    def true_position(self, name: str) -> tuple[float, float, float]:
        """Return an object's true centre (for tests and scoring, not for anchoring).

        Raises:
            KeyError: If ``name`` is not an object of this world.
        """
        x, y, z = self._lookup(name).position
        return float(x), float(y), float(z)

    def true_yaw(self, name: str) -> float:
        """Return an object's true heading (rad; for tests and scoring only).

        Raises:
            KeyError: If ``name`` is not an object of this world.
        """
        return float(self._lookup(name).yaw)

    def true_long_axis(self, name: str) -> float:
        """Return the heading of an object's long horizontal axis (rad; scoring only).

        Its heading, turned by 90° when the object is longer along its own y
        than along its x: the axis a percept's yaw measures (mod 180°).

        Raises:
            KeyError: If ``name`` is not an object of this world.
        """
        obj = self._lookup(name)
        hx, hy, _ = obj.spec.half_extents
        return float(obj.yaw) + (math.pi / 2.0 if hy > hx else 0.0)

    def held_object(self) -> str | None:
        """Return the name of the object the gripper truly holds, or None.

        Evaluator-only ground truth, like :meth:`true_position`: for tests and for
        scoring experiments after a run (did the robot grasp the coffee or the
        chocolate?). The executor must never call it; it learns what it holds only
        from its own skills and percepts.
        """
        self.client  # noqa: B018 - raises once closed
        held = self._held()
        return held.spec.name if held is not None else None

    def _lookup(self, name: str) -> _Object:
        if name not in self._objects:
            raise KeyError(
                f"no object {name!r} in {self.name}; known: {sorted(self._objects)}"
            )
        return self._objects[name]

    def _handlers(self) -> dict[type, Callable[[Any], CommandResult]]:
        """Return command type -> the method that carries it out in this world.

        Every world moves, waits, grasps and places; a world with more
        (the library's book holder and cart) adds its own.
        """
        return {
            MoveTo: self._move_to,
            Grasp: self._grasp,
            Place: self._place,
            Wait: self._wait,
            UserMoveRobot: self._user_move_robot,
            UserMoveObject: self._user_move_object,
            UserSwapObjects: self._user_swap_objects,
            UserRemoveObject: self._user_remove_object,
        }

    def apply(self, command: Command) -> CommandResult:
        """Carry out one command and let the time it takes pass.

        A command of the contract this world has no use for (a book holder's in
        a world without one) is a failed result saying so.

        Raises:
            TypeError: If ``command`` is not a command of the contract.
            RuntimeError: If the world is closed.
        """
        self.client  # noqa: B018 - raises once closed
        if not isinstance(command, get_args(Command)):
            raise TypeError(f"unknown command {command!r}")
        handler = self._handlers().get(type(command))
        if handler is None:
            return CommandResult(
                False, f"{self.name} cannot carry out {type(command).__name__}"
            )
        result = handler(command)
        if isinstance(command, (MoveTo, Wait, UserMoveRobot)):
            self._person.act(self)  # a boundary: a person may have acted unseen
        return result

    def _move_to(self, command: MoveTo) -> CommandResult:
        before = self._truth
        self._truth, self._belief = move(
            self._truth,
            self._belief,
            command.believed_pose,
            self.robot_config.motion,
            self._rng,
        )
        self._sync_robot()
        dist = math.hypot(self._truth.x - before.x, self._truth.y - before.y)
        self._wait(Wait(dist / self.robot_config.speed))
        return CommandResult(True)

    def _wait(self, command: Wait) -> CommandResult:
        self._advance(command.seconds)
        self._time += command.seconds
        return CommandResult(True)

    def _user_move_robot(self, command: UserMoveRobot) -> CommandResult:
        if command.station not in self.stations:
            raise ValueError(
                f"unknown station {command.station!r}; known: {sorted(self.stations)}"
            )
        nominal = self.stations[command.station]
        sd_xy, sd_yaw = self.robot_config.user_move_sd
        e = self._rng.normal(0.0, 1.0, 3)
        # The robot registers that it was moved and where to, but not precisely.
        self._truth = nominal.compose(Pose2D(sd_xy * e[0], sd_xy * e[1], sd_yaw * e[2]))
        self._belief = nominal
        self._sync_robot()
        return CommandResult(True, f"moved to {command.station}")

    def _user_move_object(self, command: UserMoveObject) -> CommandResult:
        return disturbances.move(self, command)

    def _user_swap_objects(self, command: UserSwapObjects) -> CommandResult:
        return disturbances.swap(self, command)

    def _user_remove_object(self, command: UserRemoveObject) -> CommandResult:
        return disturbances.remove(self, command)

    @property
    def disturbances(self) -> tuple[Disturbance, ...]:
        """Return what a person changed since the reset. EVALUATOR ONLY."""
        return tuple(self._person.done)

    def disturbable(self) -> tuple[str, ...]:
        """Return the objects a person may touch: not surfaces, not held."""
        return tuple(
            n for n, o in self._objects.items() if not o.spec.surface and not o.held
        )

    def swappable(self, first: str, second: str) -> bool:
        """Return True if a person may exchange two objects (look-alikes)."""
        return look_alikes(self._lookup(first).spec, self._lookup(second).spec)

    def _held(self) -> _Object | None:
        return next((o for o in self._objects.values() if o.held), None)

    def _arm_point(self, point: tuple[float, float, float]) -> tuple[np.ndarray, str]:
        return arm.reach_point(self, point)

    def _grasp(self, command: Grasp) -> CommandResult:
        return arm.grasp(self, command)

    def _place(self, command: Place) -> CommandResult:
        return arm.place(self, command)

    def sense(self, request: SenseRequest) -> tuple[Percept, ...]:
        """Acquire once from a sensor and return its percepts.

        Raises:
            ValueError: If the category has no detector in this world.
            TypeError: If ``request`` is not a sense request.
        """
        self.client  # noqa: B018 - raises once closed
        if isinstance(request, CameraRequest):
            return self._camera(request.category)
        if isinstance(request, HandCameraRequest):
            return self._hand_camera(request)
        if isinstance(request, NoseRequest):
            return self._nose()
        raise TypeError(f"unknown sense request {request!r}")

    def _nose(self) -> tuple[Percept, ...]:
        rc = self.robot_config
        if rc.nose_offset is None:
            raise ValueError(f"the robot in {self.name} has no electronic nose")
        self.counters.nose += 1
        nose = self._truth.from_frame(np.array([rc.nose_offset], dtype=float))[0]
        sources = [
            (o.position, o.spec.odour)
            for o in self._objects.values()
            if o.spec.odour is not None
        ]
        air = concentrations(nose, sources, rc.nose_range)
        reading = odour_reading(
            air, self._nose_drift, self._time, rc.nose, self._nose_rng
        )
        percept = nose_percept(
            self._next_id, self._time, reading, rc.nose_offset, rc.nose_range
        )
        self._next_id += 1
        return (percept,)

    def close(self) -> None:
        """Disconnect the pybullet client (idempotent)."""
        if self._client is not None:
            p.disconnect(physicsClientId=self._client)
            self._client = None

    def __enter__(self) -> BulletWorld:
        """Return the world itself."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the world."""
        self.close()
