"""The conformance check every registered world must pass."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from worlds.contract import CameraRequest, MoveTo, NoseRequest, World
from worlds.geometry import Pose2D
from worlds.percepts import Percept, Technique


class WorldCheckError(AssertionError):
    """A world broke the contract."""


def _fail(world: World, message: str) -> WorldCheckError:
    return WorldCheckError(f"world {world.name!r}: {message}")


def check_percept(percept: Percept, forbidden: set[str]) -> None:
    """Check that a percept is well formed and names nothing it should not.

    Args:
        percept: The percept.
        forbidden: Object names and body ids (as strings) that must not appear
            as field or attribute values.

    Raises:
        WorldCheckError: On a malformed or leaking percept.
    """
    if not isinstance(percept, Percept):
        raise WorldCheckError(f"sensors must return Percept, got {type(percept)}")
    if not isinstance(percept.technique, Technique):
        raise WorldCheckError("percept technique is not a Technique")
    for f in dataclasses.fields(percept):
        value = getattr(percept, f.name)
        if isinstance(value, str) and value in forbidden:
            raise WorldCheckError(f"percept field {f.name} holds {value!r}")
    for key in percept.attributes:
        if key in forbidden or set(key.split("_")) & forbidden:
            raise WorldCheckError(f"percept attribute {key!r} names an object")
    if percept.bbox is not None and min(percept.bbox) < 0:
        raise WorldCheckError(f"bbox {percept.bbox} leaves the image")
    cov = np.asarray(percept.position_cov)
    if np.linalg.eigvalsh(cov).min() < -1e-12:
        raise WorldCheckError("position covariance is not positive semi-definite")
    if "visible_fraction" in percept.attributes and not (
        0.0 <= percept.attributes["visible_fraction"] <= 1.0
    ):
        raise WorldCheckError("visible_fraction outside [0, 1]")


def _signature(percepts: tuple[Percept, ...]) -> list[tuple]:
    return [
        (
            p.percept_id,
            p.sensor,
            p.category,
            p.position,
            tuple(sorted(p.attributes.items())),
        )
        for p in percepts
    ]


def check_world(world: World, seed: int = 0) -> None:
    """Run the contract checks on ``world`` and close it.

    Checks: it is a :class:`World`; every detector returns valid percepts that
    hold no object name; a reset with the same seed replays the same percepts
    (determinism), ids are fresh across cycles; the belief is a finite pose;
    a move changes the belief; closing is clean and idempotent, and a closed
    world refuses work.

    Args:
        world: A freshly made world; it is closed on return.
        seed: Seed for the determinism check.

    Raises:
        WorldCheckError: On the first broken rule.
    """
    if not isinstance(world, World):
        raise WorldCheckError(f"{type(world).__name__} does not implement World")
    try:
        # A name that is also a class ("table") is what the detector reports anyway.
        names = set(getattr(world, "object_names", lambda: ())())
        forbidden = names - set(world.categories)
        runs = []
        for _ in range(2):
            world.reset(seed)
            if world.time != 0.0 or world.counters.total_vision() != 0:
                raise _fail(world, "reset did not zero the clock and counters")
            percepts: list[Percept] = []
            for category in world.categories:
                percepts.extend(world.sense(CameraRequest(category)))
            robot = getattr(world, "robot_config", None)
            if robot is not None and robot.nose_offset is not None:
                percepts.extend(world.sense(NoseRequest()))
            runs.append(tuple(percepts))
        if not runs[0]:
            raise _fail(world, "no sensor sees anything after reset")
        if _signature(runs[0]) != _signature(runs[1]):
            raise _fail(world, "two resets with the same seed gave different percepts")
        ids = [p.percept_id for p in runs[0]]
        if len(set(ids)) != len(ids):
            raise _fail(world, "percept ids repeat within an episode")
        camera = getattr(world, "camera_config", None)
        for percept in runs[0]:
            check_percept(percept, forbidden)
            if camera is not None and percept.bbox is not None:
                if percept.bbox[2] >= camera.width or percept.bbox[3] >= camera.height:
                    raise _fail(world, f"bbox {percept.bbox} leaves the image")
        if sum(world.counters.camera.values()) != len(world.categories):
            raise _fail(world, "camera acquisitions were not counted per request")
        belief = world.pose_belief()
        if not all(map(math.isfinite, (belief.x, belief.y, belief.yaw))):
            raise _fail(world, "belief pose is not finite")
        target = belief.compose(Pose2D(0.2, 0.0, 0.1))
        if not world.apply(MoveTo(target)).success or world.pose_belief() != target:
            raise _fail(world, "a move did not update the belief to its target")
    finally:
        world.close()
    world.close()  # closing twice is harmless
    try:
        world.pose_belief()
    except RuntimeError:
        return
    raise _fail(world, "a closed world still answers")
