"""Scene layouts: what stands where, and the one code path that builds a layout.

A :class:`Layout` is plain data — static scenery, objects placed on the ground or
on one another, the robot's start pose and the world model's prior. Every
:class:`LaidOutWorld` returns one per reset from :meth:`LaidOutWorld.layout` and
the base class builds it; the suitcase and coffee scenarios and the user-built
:class:`~worlds.custom.CustomWorld` all go through :meth:`LaidOutWorld._build`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from worlds.geometry import Pose2D, check_finite_point
from worlds.scene import ObjectSpec
from worlds.world import BulletWorld


@dataclass(frozen=True, slots=True)
class Scenery:
    """A static box no detector fires on (floor, wall, road); things may stand on it.

    Raises:
        ValueError: On non-positive or non-finite sizes, or a colour out of [0, 1].
    """

    half_extents: tuple[float, float, float]
    centre: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    yaw: float = 0.0

    def __post_init__(self) -> None:
        check_finite_point("scenery half_extents", self.half_extents)
        check_finite_point("scenery centre", (*self.centre, self.yaw))
        if len(self.half_extents) != 3 or min(self.half_extents) <= 0.0:
            raise ValueError(f"scenery needs 3 positive half sizes: {self.half_extents}")
        if len(self.rgba) != 4 or not all(0.0 <= c <= 1.0 for c in self.rgba):
            raise ValueError(f"colours are 4 values in [0, 1], got {self.rgba}")


@dataclass(frozen=True, slots=True)
class Placed:
    """An object and where it stands: on the ground (z = 0) or on another object.

    Attributes:
        spec: What the object is and how it looks.
        x: Centre x in the world frame (m).
        y: Centre y in the world frame (m).
        yaw: Heading (rad); a label is on the +x face.
        on: Name of an object placed earlier (a ``surface``) it stands on, or
            ``None`` for the ground.

    Raises:
        ValueError: If the coordinates are not finite.
    """

    spec: ObjectSpec
    x: float
    y: float
    yaw: float = 0.0
    on: str | None = None

    def __post_init__(self) -> None:
        check_finite_point(f"{self.spec.name} placement", (self.x, self.y, self.yaw))


@dataclass(frozen=True, slots=True)
class Layout:
    """A whole scene: scenery, placed objects, the robot's start, the prior.

    Attributes:
        objects: The objects, in creation order (one standing on another comes
            after it).
        scenery: Static boxes; objects may be put down on them.
        start: The robot's true and believed pose after a reset.
        expected: The world model's prior (x, y) per object (world frame); by
            default, where each object is placed. Give it to make the prior
            differ from the truth (the suitcase world adds noise). Points only:
            a CLI scenario's run takes them with σ 0.2 m
            (``executor.resolution.priors.PRIOR_STD``); a σ of its own or a
            region is given to ``executor.api.run_problem``'s ``expected=``,
            which does not read this.

    Raises:
        ValueError: On a repeated name, an ``on`` that is not an earlier surface
            object, or a prior for an object that is not placed.
    """

    objects: tuple[Placed, ...]
    scenery: tuple[Scenery, ...] = ()
    start: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    expected: Mapping[str, tuple[float, float]] | None = None

    def __post_init__(self) -> None:
        surfaces: set[str] = set()
        names: set[str] = set()
        for item in self.objects:
            name = item.spec.name
            if name in names:
                raise ValueError(f"object {name!r} is placed twice")
            if item.on is not None and item.on not in surfaces:
                raise ValueError(
                    f"object {name!r} stands on {item.on!r}, which is not a surface "
                    "placed before it"
                )
            names.add(name)
            if item.spec.surface:
                surfaces.add(name)
        if self.expected is not None:
            unknown = sorted(set(self.expected) - names)
            if unknown:
                raise ValueError(f"prior positions for objects not placed: {unknown}")
            object.__setattr__(self, "expected", MappingProxyType(dict(self.expected)))

    def prior(self) -> dict[str, tuple[float, float]]:
        """Return the world model's prior (x, y) per object (see ``expected``)."""
        if self.expected is not None:
            return dict(self.expected)
        return {item.spec.name: (item.x, item.y) for item in self.objects}


class LaidOutWorld(BulletWorld):
    """A world whose scene is a :class:`Layout`; subclasses say which one.

    Subclasses implement :meth:`layout`; :meth:`_build` creates the scenery (the
    surfaces things may be placed on), then each object with its bottom on the
    ground or on the top of the object it stands on.
    """

    def layout(self, rng: np.random.Generator) -> Layout:
        """Return the scene for this reset (draw any randomness from ``rng``)."""
        raise NotImplementedError

    def _build(self, rng: np.random.Generator) -> Pose2D:
        layout = self.layout(rng)
        self._surfaces = [
            self._add_static(s.half_extents, s.centre, s.rgba, s.yaw)
            for s in layout.scenery
        ]
        tops: dict[str, float] = {}
        for item in layout.objects:
            half_height = item.spec.half_extents[2]
            z = (0.0 if item.on is None else tops[item.on]) + half_height
            self._add(item.spec, (item.x, item.y, z), item.yaw)
            tops[item.spec.name] = z + half_height
        self._prior = layout.prior()
        return layout.start

    def expected_positions(self) -> dict[str, tuple[float, float]]:
        """Return the world model's prior (x, y) per object (world frame)."""
        return dict(self._prior)
