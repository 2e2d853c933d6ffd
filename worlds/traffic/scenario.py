"""A helicopter's downward camera over a road network with a bridge."""

from __future__ import annotations

import math

import numpy as np

from worlds.camera import CameraConfig, Frame
from worlds.contract import CommandResult, UserMoveObject, UserRemoveObject
from worlds.disturbances import AWAY
from worlds.geometry import Pose2D
from worlds.percepts import Percept, Technique
from worlds.robot import MotionNoise, RobotConfig
from worlds.scene import ObjectSpec
from worlds.world import BulletWorld

#: Symbolic knowledge of the road network: nodes with world (x, y) in metres and
#: the level of the road through them (0 ground, 1 bridge deck), and roads as
#: edges. Cars change roads only at a shared node; the two roads share none (the
#: upper one runs on an elevated deck and passes over the lower one at the bridge).
ROAD_GRAPH: dict[str, object] = {
    "nodes": {
        "west": {"xy": (-40.0, 0.0), "level": 0},
        "under-bridge": {"xy": (0.0, 0.0), "level": 0},
        "east": {"xy": (40.0, 0.0), "level": 0},
        "south": {"xy": (0.0, -40.0), "level": 1},
        "on-bridge": {"xy": (0.0, 0.0), "level": 1},
        "north": {"xy": (0.0, 40.0), "level": 1},
    },
    "edges": [
        {"from": "west", "to": "under-bridge", "road": "lower"},
        {"from": "under-bridge", "to": "east", "road": "lower"},
        {"from": "south", "to": "on-bridge", "road": "upper"},
        {"from": "on-bridge", "to": "north", "road": "upper"},
    ],
    "bridge": {"road": "upper", "over": "lower", "x": (-4.0, 4.0), "y": (-30.0, 30.0)},
}

#: Predicate grounding per object type (format: see ``worlds.suitcase``).
GROUNDING: dict[str, dict[str, dict[str, object]]] = {
    "car": {
        "red": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (-30.0, -15.0, 15.0, 30.0),
            "period": 360.0,  # red straddles 0°: 358° is as red as 2°
        },
        "small": {
            "attribute": "size",
            "membership": "trapezoid",
            "params": (2.0, 3.0, 6.0, 7.0),
        },
    },
}

#: The world model: two cars that look the same; car1 is the one being followed.
DESCRIPTIONS: dict[str, dict[str, object]] = {
    "car1": {"type": "car", "predicates": frozenset({"red", "small"})},
    "car2": {"type": "car", "predicates": frozenset({"red", "small"})},
}

#: Symbolic knowledge of which road each car drives on (not perceivable).
ROADS: dict[str, str] = {"car1": "lower", "car2": "upper"}

#: The node each car enters at (the problem's ``(at car node)``).
START_NODES: dict[str, str] = {"car1": "west", "car2": "south"}

#: How far from its start node a car may be when the task starts (m): a quarter of
#: its 40 m edge, the prior's σ per axis.
START_SD = 10.0

DECK_HEIGHT = 5.0
_CAR = (2.2, 0.9, 0.7)
_RED = (0.8, 0.1, 0.1, 1.0)


class TrafficWorld(BulletWorld):
    """Car1 drives east on the lower road; car2 crosses the bridge northward.

    Both reach the bridge's centre at the same time ``meet_time`` (which varies
    a little with the seed), so car2 appears where car1 would have been.

    The helicopter's camera runs at ``frame_rate`` images a second: a follower
    takes one head-camera image every ``1 / frame_rate`` seconds of world time.

    Args:
        speed: Car speed (m/s, > 0).
        frame_rate: Head-camera images per second (Hz, > 0).
        **kwargs: Passed to :class:`~worlds.world.BulletWorld`.

    Raises:
        ValueError: If ``speed`` or ``frame_rate`` is not positive and finite.
    """

    name = "traffic"
    #: A detector is trained for this world (worlds/detector_model.json).
    default_detector = "pixels"

    #: About a run's world time less its last seconds (s).
    disturbance_horizon = 10.0

    def __init__(
        self, *, speed: float = 5.0, frame_rate: float = 10.0, **kwargs
    ) -> None:
        if not math.isfinite(speed) or speed <= 0.0:
            raise ValueError(f"car speed must be finite and > 0, got {speed}")
        if not math.isfinite(frame_rate) or frame_rate <= 0.0:
            raise ValueError(f"frame rate must be finite and > 0, got {frame_rate}")
        self.speed = speed
        self.frame_rate = frame_rate
        self._sources: dict[int, str] = {}
        super().__init__(**kwargs)

    @classmethod
    def default_robot(cls) -> RobotConfig:
        """Return the helicopter: camera 40 m up looking down, no arm, no nose."""
        return RobotConfig(
            camera_height=40.0,
            camera_forward=0.0,
            camera_pitch_deg=-90.0,
            motion=MotionNoise(0.01, 0.005, 0.001),
            arm=None,
            nose_offset=None,
            speed=15.0,
            body=False,
        )

    @classmethod
    def default_camera(cls) -> CameraConfig:
        """Return a monocular camera that sees the ground from 40 m.

        Without depth, car 2 on the deck is placed on the ground under it: at
        the bridge it shows where car 1 would have been (seed 001, Fig. 10).
        """
        return CameraConfig(near=1.0, far=100.0, min_pixels=20, monocular=True)

    def _build(self, rng: np.random.Generator) -> Pose2D:
        grass = (0.3, 0.5, 0.25, 1.0)
        asphalt = (0.35, 0.35, 0.37, 1.0)
        self._surfaces = [
            self._add_static((30.0, 30.0, 0.05), (0.0, 0.0, -0.05), grass)
        ]
        self._add_static((30.0, 3.5, 0.02), (0.0, 0.0, 0.02), asphalt)
        deck = self._add_static(
            (4.0, 30.0, 0.3), (0.0, 0.0, DECK_HEIGHT - 0.3), asphalt
        )
        self._surfaces.append(deck)
        for sy in (-1, 1):
            self._add_static(
                (0.3, 30.0, 0.2),
                (sy * 3.8, 0.0, DECK_HEIGHT + 0.2),
                (0.6, 0.6, 0.6, 1.0),
            )
        self._sources = {}
        self._offsets = {"car1": 0.0, "car2": 0.0}  # along the road, by a person
        self.meet_time = 6.0 + float(rng.uniform(-0.5, 0.5))
        for name in ("car1", "car2"):
            spec = ObjectSpec(
                name, "car", "box", _CAR, _RED, technique=Technique.COLOUR_SEGMENTATION
            )
            self._add(spec, (0.0, 0.0, 0.0), 0.0)
        self._place_cars(0.0)
        return Pose2D(-self.speed * self.meet_time * 0.6, 0.0, 0.0)

    def grounding(self) -> dict[str, dict[str, dict[str, object]]]:
        """Return :data:`GROUNDING`."""
        return GROUNDING

    def descriptions(self) -> dict[str, dict[str, object]]:
        """Return :data:`DESCRIPTIONS`."""
        return DESCRIPTIONS

    def expected_positions(self) -> dict[str, tuple[tuple[float, float], float]]:
        """Return each car's start node with σ :data:`START_SD`: where Find looks first.

        The two cars look alike; the problem places car1 at the west end of the
        lower road and car2 at the south end of the upper one. With this prior,
        Find takes the look-alike near car1's start node, not the one on the far
        road (whose region, cut by the image border, can show either axis).
        """
        nodes = ROAD_GRAPH["nodes"]
        assert isinstance(nodes, dict)
        out = {}
        for car, node in START_NODES.items():
            x, y = nodes[node]["xy"]
            out[car] = ((float(x), float(y)), START_SD)
        return out

    def road_graph(self) -> dict[str, object]:
        """Return :data:`ROAD_GRAPH`, the symbolic knowledge of the roads."""
        return ROAD_GRAPH

    def car_state(self, name: str, t: float) -> tuple[np.ndarray, float]:
        """Return a car's scripted centre and heading at time ``t``.

        Raises:
            KeyError: If ``name`` is not a car.
        """
        # Signed distance past the bridge centre (a person's move shifts it).
        s = self.speed * (t - self.meet_time) + self._offsets.get(name, 0.0)
        if name in self.removed:
            return np.array([0.0, 0.0, AWAY]), 0.0
        if name == "car1":
            return np.array([s, 0.0, _CAR[2] + 0.04]), 0.0
        if name == "car2":
            return np.array([0.0, s, DECK_HEIGHT + _CAR[2]]), math.pi / 2.0
        raise KeyError(f"no car {name!r}; the cars are car1 and car2")

    def percept_source(self, percept_id: int) -> str | None:
        """Return which car produced a head-camera percept. EVALUATOR ONLY.

        The percepts themselves carry no identity; this private record exists so
        that a benchmark or test can score referential correctness afterwards. An
        executor must never consult it to decide anything (the world port does not
        offer it).

        Args:
            percept_id: ``percept_id`` of a head-camera percept since the last reset.

        Returns:
            ``"car1"`` or ``"car2"``, or None for an id this world did not emit.
        """
        return self._sources.get(int(percept_id))

    #: The evaluator records every head-camera image's id buffer.
    evaluates_frames = True

    def _acquired(self, frame: Frame, percepts: tuple[Percept, ...]) -> None:
        """Record which car produced each percept (see :meth:`percept_source`)."""
        # Evaluator only: noise perturbs a percept's attributes and position, not
        # its box. The car owning most of the id buffer's pixels inside the box
        # produced it, if they fill at least a quarter of the box and are at
        # least 30% of that car's pixels in view, and no other car's box holds
        # as much of it: a spurious patch holds no car, a merged region two.
        # Either part of a car split by an occluder is that car's.
        assert frame.seg is not None
        body = np.where(frame.seg >= 0, frame.seg & 0xFFFFFF, -1)
        cars = {name: body == obj.body for name, obj in self._objects.items()}
        shown = {name: int(mask.sum()) for name, mask in cars.items()}
        for percept in percepts:
            if percept.bbox is None:
                continue
            u0, v0, u1, v1 = percept.bbox
            area = (u1 - u0 + 1) * (v1 - v0 + 1)
            inside = {
                name: int(mask[v0 : v1 + 1, u0 : u1 + 1].sum())
                for name, mask in cars.items()
            }
            best = max(inside, key=inside.__getitem__)
            others = [
                n
                for n in inside
                if n != best and shown[n] and inside[n] >= 0.3 * shown[n]
            ]
            if (
                inside[best] > 0
                and inside[best] >= 0.25 * area
                and inside[best] >= 0.3 * shown[best]
                and not others
            ):
                self._sources[percept.percept_id] = best

    def swappable(self, first: str, second: str) -> bool:
        """Return False: each car drives on its own road, no one exchanges them."""
        return False

    def _user_move_object(self, command: UserMoveObject) -> CommandResult:
        """Shift a car along its road by the move's length in the road's direction."""
        position, yaw = self.car_state(command.name, self._time)
        dx, dy = command.true_x - position[0], command.true_y - position[1]
        shift = dx * math.cos(yaw) + dy * math.sin(yaw)
        self._offsets[command.name] += shift
        self._place_cars(self._time)
        return CommandResult(True, f"{command.name} moved {shift:+.2f} m along its road")

    def _user_remove_object(self, command: UserRemoveObject) -> CommandResult:
        """Take a car off the road (it is gone)."""
        self.car_state(command.name, self._time)  # raises for a name that is no car
        self.removed.add(command.name)
        self._place_cars(self._time)
        return CommandResult(True, f"{command.name} left the road")

    def _place_cars(self, t: float) -> None:
        for name in ("car1", "car2"):
            position, yaw = self.car_state(name, t)
            self._set_object(self._objects[name], position, yaw)

    def _advance(self, seconds: float) -> None:
        self._place_cars(self._time + seconds)

    def overview_camera(self) -> tuple[np.ndarray, np.ndarray]:
        """Return an oblique eye over the bridge."""
        return np.array([-35.0, -35.0, 30.0]), np.array([0.0, 0.0, 0.0])
