"""A person who changes the scene while the robot does not see: the ``disturb`` knob.

With ``Faults(disturb=KIND, disturb_rate=R)`` a world draws, at each reset and
from a stream of its own (``(seed, 0xD157)``), a Poisson(R) number of
disturbances, each due at a time drawn uniformly over the world's
``disturbance_horizon`` (seconds of world time, about a run's length). After
every robot move, wait or push (a *boundary*) the first due disturbance is
applied when the scene offers what it needs among the objects the robot does
not see; otherwise it waits for the next boundary. One that never finds its
objects before the run ends does not happen. A person:

* **swap**: exchanges two look-alikes (same class, colour, shape and size),
  neither of them seen. A person whose swap is due while the robot's last look
  showed one of them steps in front of the head camera first: from that
  boundary on, every head-camera image shows the person and no object (a look
  that saw nothing, :meth:`Person.blocks_view`), and at the first boundary after
  such an image the person swaps the two and steps away;
* **move**: puts one object that is not seen 5 cm to 1 m away (:data:`MOVE_RANGE`,
  a uniform direction), wholly on the surface it stands on (rays down at the new
  place meet that table, shelf or floor at the same height), clear of the other
  objects and of the robot;
* **remove**: takes one object that is not seen away.

*Seen* means in the robot's last look: an object of the class requested has at
least the camera's ``min_pixels`` of its own in a head-camera image taken
since the last boundary (occluded pixels do not count), or, if none was taken
since, in the images of the last interval that had one. A failed acquisition is
a look that saw nothing. Objects being held, surfaces (tables, carts) and
objects already taken away are never disturbed.

The person acts through world commands (:class:`UserSwapObjects`,
:class:`worlds.contract.UserMoveObject`, :class:`UserRemoveObject`), which a
test may also give directly. What happened is kept in the world's evaluator-only
``disturbances`` (:class:`Disturbance`): the executor never sees it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from worlds.bullet import pybullet as p
from worlds.camera import Frame, Target
from worlds.contract import (
    Command,
    CommandResult,
    UserMoveObject,
    UserRemoveObject,
    UserSwapObjects,
)
from worlds.geometry import Pose2D
from worlds.scene import ObjectSpec


class Scene(Protocol):
    """What a person needs of the world (:class:`worlds.world.BulletWorld`)."""

    removed: set[str]

    @property
    def client(self) -> int:
        """Return the pybullet client id."""

    @property
    def _objects(self) -> Mapping[str, Any]:
        """Return every object's runtime state by name."""

    @property
    def time(self) -> float:
        """Return the world time (s)."""

    def apply(self, command: Command) -> CommandResult:
        """Carry out a command."""

    def disturbable(self) -> tuple[str, ...]:
        """Return the objects a person may touch."""

    def swappable(self, first: str, second: str) -> bool:
        """Return True if a person may exchange the two."""

    def true_position(self, name: str) -> tuple[float, float, float]:
        """Return an object's true centre."""

    def true_pose(self) -> Pose2D:
        """Return the robot's true pose."""

    def _lookup(self, name: str) -> Any:
        """Return an object's runtime state."""

    def _set_object(self, obj: Any, position: np.ndarray, yaw: float) -> None:
        """Put an object at a position and heading."""


#: Tag of the disturbances' own random stream (``(seed, STREAM)``).
STREAM = 0xD157

#: How far a person moves an object (m): uniform in this range.
MOVE_RANGE = (0.05, 1.0)

#: A moved object keeps this clearance (m) to every other object's footprint.
CLEARANCE = 0.03

#: ...and stays this far (m) from the robot's centre.
ROBOT_CLEARANCE = 0.5

#: Destinations drawn for one move before it waits for the next boundary.
TRIES = 20

#: Where a removed object is kept (far below the floor, out of every sensor).
AWAY = -100.0

#: A ray finding the surface under an object starts this far (m) above its bottom.
PROBE = 0.02

#: A moved object's new surface is the old one at the same height, within this (m).
LEVEL = 0.005

#: The footprint's corner rays stand at its radius times this along each axis.
SQRT_HALF = math.sqrt(0.5)


@dataclass(frozen=True, slots=True)
class Disturbance:
    """One change a person made to the scene (evaluator-only).

    Attributes:
        time: World time when it was made (s).
        kind: ``swap``, ``move`` or ``remove``.
        objects: The objects it changed.
        detail: One line: what was done (``cup1 moved 0.41 m``).
    """

    time: float
    kind: str
    objects: tuple[str, ...]
    detail: str


def look_alikes(a: ObjectSpec, b: ObjectSpec) -> bool:
    """Return True if no camera attribute tells ``a`` from ``b``.

    Labels and odours do not count: the label is what a swap hides from the
    camera far away, the odour what only the nose tells.
    """
    return (
        a.name != b.name
        and a.category == b.category
        and a.shape == b.shape
        and a.rgba == b.rgba
        and a.half_extents == b.half_extents
    )


class Person:
    """The disturbances of one reset: when they are due, what the robot saw.

    Args:
        kind: The ``disturb`` knob (``none`` draws nothing).
        rate: Mean disturbances a run.
        horizon: The world's ``disturbance_horizon`` (s).
        rng: The disturbances' own stream.
    """

    def __init__(
        self, kind: str, rate: float, horizon: float, rng: np.random.Generator
    ) -> None:
        self.kind = kind
        self.rng = rng
        count = 0 if kind == "none" else int(rng.poisson(rate))
        self.due = sorted(float(t) for t in rng.uniform(0.0, horizon, count))
        self.done: list[Disturbance] = []
        self._seen: set[str] | None = None  # the last look's objects (None: none)
        self._looked = False  # an image since the last boundary
        self._blocking = False  # standing in front of the head camera

    def blocks_view(self) -> bool:
        """Return True if the person stands in front of the head camera.

        A head-camera image then shows the person and no object: the world
        returns no percept for it, and notes it as a look that saw nothing.
        """
        return self._blocking

    def saw(self, frame: Frame | None, targets: list[Target], min_pixels: int) -> None:
        """Note a head-camera acquisition: its objects of the class asked for.

        Args:
            frame: The image measured, or None for a failed acquisition.
            targets: The objects of the class asked for.
            min_pixels: Fewest pixels of an object that the camera detects.
        """
        if not self.due:
            return  # nothing left to make: what the robot saw no longer matters
        if not self._looked:
            self._seen, self._looked = set(), True
        if frame is None or self._seen is None:
            return
        assert frame.seg is not None, "the person reads the id buffer"
        body = np.where(frame.seg >= 0, frame.seg & 0xFFFFFF, -1)
        for target in targets:
            if int(np.count_nonzero(body == target.bodies[0])) >= min_pixels:
                self._seen.add(target.spec.name)

    def unseen(self, name: str) -> bool:
        """Return True if the robot's last look did not show ``name``."""
        return self._seen is None or name not in self._seen

    def act(self, world: Scene) -> None:
        """At a boundary: make the first due disturbance if the scene allows it.

        A due swap whose look-alikes the last look showed makes the person step
        in front of the head camera (:meth:`blocks_view`) until it is made.
        """
        if self.due and self.due[0] <= world.time:
            command = _choose(self, world)
            if command is not None:
                result = world.apply(command)
                if result.success:
                    self.due.pop(0)
                    detail = result.message
                    if self._blocking:
                        detail += ", a person standing before the camera"
                    self._blocking = False
                    self.done.append(
                        Disturbance(world.time, self.kind, _names(command), detail)
                    )
            elif self.kind == "swap" and _pairs(world, list(world.disturbable())):
                self._blocking = True
        self._looked = False


def _names(command: Any) -> tuple[str, ...]:
    if isinstance(command, UserSwapObjects):
        return (command.first, command.second)
    return (command.name,)


def _choose(person: Person, world: Scene) -> Any:
    """Return the command of the first due disturbance, or None if none fits now."""
    candidates = [
        name
        for name in world.disturbable()
        if person.unseen(name) and name not in world.removed
    ]
    if not candidates:
        return None
    rng = person.rng
    if person.kind == "remove":
        return UserRemoveObject(candidates[int(rng.integers(len(candidates)))])
    if person.kind == "swap":
        pairs = _pairs(world, candidates)
        if not pairs:
            return None
        return UserSwapObjects(*pairs[int(rng.integers(len(pairs)))])
    name = candidates[int(rng.integers(len(candidates)))]
    target = _destination(world, name, rng)
    return None if target is None else UserMoveObject(name, *target)


def _pairs(world: Scene, names: list[str]) -> list[tuple[str, str]]:
    """Return the pairs of look-alikes among ``names`` a person may exchange."""
    names = [n for n in names if n not in world.removed]
    return [
        (a, b)
        for i, a in enumerate(names)
        for b in names[i + 1 :]
        if world.swappable(a, b)
    ]


def _destination(
    world: Scene, name: str, rng: np.random.Generator
) -> tuple[float, float] | None:
    """Return where a person puts ``name`` down, or None if no place is free.

    The place is on the surface the object stands on (a table, a cart's shelf,
    the floor): rays down at the new place must meet that surface at the height
    it has under the object, so nothing is left in mid-air beside a shelf or
    half over a table's edge.
    """
    x, y, z = world.true_position(name)
    obj = world._lookup(name)
    spec = obj.spec
    bottom = z - spec.half_extents[2]
    robot = world.true_pose()
    # Out of the way, so that the rays see what lies below it.
    world._set_object(obj, np.array([x, y, AWAY]), obj.yaw)
    try:
        support = _below(world, x, y, bottom)
        for _ in range(TRIES):
            distance = float(rng.uniform(*MOVE_RANGE))
            angle = float(rng.uniform(-math.pi, math.pi))
            nx, ny = x + distance * math.cos(angle), y + distance * math.sin(angle)
            if math.hypot(nx - robot.x, ny - robot.y) < ROBOT_CLEARANCE:
                continue
            if not all(
                _clear(world, name, spec, other, nx, ny)
                for other in world.disturbable()
            ):
                continue
            if _stands(world, spec, support, bottom, nx, ny):
                return nx, ny
        return None
    finally:
        world._set_object(obj, np.array([x, y, z]), obj.yaw)


def _below(world: Scene, x: float, y: float, bottom: float) -> tuple[int, float]:
    """Return the body a ray down from just above ``bottom`` meets, and where.

    ``(-1, nan)`` when the ray meets nothing.
    """
    hit = p.rayTest(
        (x, y, bottom + PROBE), (x, y, bottom - 1.0), physicsClientId=world.client
    )[0]
    if hit[0] < 0:
        return -1, math.nan
    return int(hit[0]), float(hit[3][2])


def _stands(
    world: Scene,
    spec: ObjectSpec,
    support: tuple[int, float],
    bottom: float,
    x: float,
    y: float,
) -> bool:
    """Return True if ``spec`` at (x, y) stands wholly on the surface ``support``.

    Rays at the footprint's centre and at four points of its rim must all meet
    the same body at the same height.
    """
    body, top = support
    if body < 0:
        return False
    r = _radius(spec) * SQRT_HALF
    for dx, dy in ((0.0, 0.0), (r, r), (r, -r), (-r, r), (-r, -r)):
        hit, height = _below(world, x + dx, y + dy, bottom)
        if hit != body or abs(height - top) > LEVEL:
            return False
    return True


def _clear(
    world: Scene, name: str, spec: ObjectSpec, other: str, x: float, y: float
) -> bool:
    """Return True if ``name`` at (x, y) keeps clear of ``other``."""
    if other == name or other in world.removed:
        return True
    ox, oy, _ = world.true_position(other)
    gap = _radius(spec) + _radius(world._lookup(other).spec) + CLEARANCE
    return math.hypot(x - ox, y - oy) >= gap


def _radius(spec: ObjectSpec) -> float:
    """Return the radius of an object's footprint (m)."""
    return math.hypot(spec.half_extents[0], spec.half_extents[1])


def swap(world: Scene, command: UserSwapObjects) -> CommandResult:
    """Exchange the places of two objects (a person's swap)."""
    a, b = world._lookup(command.first), world._lookup(command.second)
    if a.held or b.held:
        return CommandResult(False, "the robot is holding one of them")
    pa, ya, pb, yb = a.position.copy(), a.yaw, b.position.copy(), b.yaw
    world._set_object(a, pb, yb)
    world._set_object(b, pa, ya)
    return CommandResult(True, f"{command.first} and {command.second} swapped")


def move(world: Scene, command: UserMoveObject) -> CommandResult:
    """Put an object at (x, y), at the height it stood (a person's move)."""
    obj = world._lookup(command.name)
    if obj.held:
        return CommandResult(False, "the robot is holding it")
    before = obj.position.copy()
    world._set_object(obj, np.array([command.true_x, command.true_y, obj.position[2]]), obj.yaw)
    moved = math.hypot(command.true_x - before[0], command.true_y - before[1])
    return CommandResult(True, f"{command.name} moved {moved:.2f} m")


def remove(world: Scene, command: UserRemoveObject) -> CommandResult:
    """Take an object out of the scene (a person's removal)."""
    obj = world._lookup(command.name)
    if obj.held:
        return CommandResult(False, "the robot is holding it")
    world.removed.add(command.name)
    world._set_object(obj, np.array([obj.position[0], obj.position[1], AWAY]), obj.yaw)
    return CommandResult(True, f"{command.name} taken away")
