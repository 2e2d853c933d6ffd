"""Labelled nose readings from coffee worlds: the training data of a learned smell.

The robot is put with its nose near one cup or the other, in many coffee worlds
(each a fresh sensor unit with its own drift state and room humidity), and smells;
time passes between readings so that the baseline drifts. Each reading is labelled
with what the nearest cup truly holds. The labels, the true poses used to place
the nose, and the distances come from the world's evaluator-only truth: this is
training data, made offline; the executor never calls it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from worlds.coffee.scenario import CoffeeWorld
from worlds.contract import MoveTo, NoseRequest, Wait
from worlds.faults import Faults
from worlds.geometry import Pose2D
from worlds.nose import ATTRIBUTES

#: World seeds of the training worlds are drawn at or above this, away from the
#: seeds (0, 1, ...) the experiments evaluate.
FIRST_WORLD_SEED = 10_000


@dataclass(frozen=True, slots=True, eq=False)
class LabelledReadings:
    """Nose readings with their true labels.

    Attributes:
        channels: The attribute of each column (``odour_0``…).
        readings: (n, C) raw readings.
        labels: (n,) what the nearest cup holds (``coffee`` or ``chocolate``).
        worlds: (n,) the world seed of each reading (a group: one sensor unit).
        distances: (n,) true distance from the nose to the nearest cup (m).
        times: (n,) world time of each reading (s).
    """

    channels: tuple[str, ...]
    readings: np.ndarray
    labels: np.ndarray
    worlds: np.ndarray
    distances: np.ndarray
    times: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.labels)
        if self.readings.shape != (n, len(self.channels)):
            raise ValueError(
                f"readings must be ({n}, {len(self.channels)}), "
                f"got {self.readings.shape}"
            )
        if not len(self.worlds) == len(self.distances) == len(self.times) == n:
            raise ValueError("every reading needs a world, a distance and a time")

    def __len__(self) -> int:
        return len(self.labels)


def _nose_near(
    world: CoffeeWorld, cup: str, rng: np.random.Generator, max_offset: float
) -> None:
    """Drive so that the nose ends about ``max_offset`` or less from ``cup``."""
    x, y, _ = world.true_position(cup)
    r = max_offset * math.sqrt(float(rng.uniform()))  # uniform over the disc
    phi = float(rng.uniform(0.0, math.tau))
    yaw = float(rng.uniform(-0.4, 0.4))
    forward = world.robot_config.nose_offset
    assert forward is not None  # the coffee robot has a nose
    nose_x, nose_y = x + r * math.cos(phi), y + r * math.sin(phi)
    goal = Pose2D(
        nose_x - forward[0] * math.cos(yaw) + forward[1] * math.sin(yaw),
        nose_y - forward[0] * math.sin(yaw) - forward[1] * math.cos(yaw),
        yaw,
    )
    # The command is in the believed frame: aim the believed pose so the true one
    # lands on the goal (one move's odometry error remains).
    relative = world.true_pose().inverse().compose(goal)
    world.apply(MoveTo(world.pose_belief().compose(relative)))


def collect_readings(
    seed: int,
    worlds: int = 60,
    per_world: int = 20,
    max_offset: float = 0.15,
    max_wait: float = 30.0,
    noise_scale: float = 1.0,
    per_placement: int = 1,
) -> LabelledReadings:
    """Smell near the cups of many coffee worlds and label every reading.

    Args:
        seed: Seeds the world seeds and where the nose goes.
        worlds: How many worlds (sensor units) to visit.
        per_world: Readings per world, alternating between the two cups.
        max_offset: The nose ends within about this horizontal distance (m) of
            the cup it visits.
        max_wait: Up to this much world time passes between readings (s).
        noise_scale: The worlds' sensor noise scale K (``Faults``): the
            nose's noise, offset, gain and drift deviations times K.
        per_placement: Readings taken in a row, no time passing, at each
            placement of the nose (as a robot smells one object several times);
            a placement's readings are consecutive. ``per_world`` counts
            placements.

    Returns:
        The readings, in the order they were taken (deterministic for ``seed``).

    Raises:
        ValueError: On non-positive counts, a negative offset or wait, or a bad
            noise scale.
    """
    if worlds < 1 or per_world < 1 or per_placement < 1:
        raise ValueError(
            f"need worlds >= 1, per_world >= 1 and per_placement >= 1, got "
            f"{worlds}, {per_world}, {per_placement}"
        )
    if max_offset < 0.0 or max_wait < 0.0:
        raise ValueError("max_offset and max_wait must be >= 0")
    rng = np.random.default_rng(seed)
    world_seeds = rng.integers(FIRST_WORLD_SEED, 2**31 - 1, size=worlds)
    rows, labels, groups, distances, times = [], [], [], [], []
    faults = Faults(noise_scale=noise_scale)
    world = CoffeeWorld(seed=int(world_seeds[0]), faults=faults)
    try:
        for world_seed in world_seeds:
            world.reset(int(world_seed))
            for k in range(per_world):
                _nose_near(world, ("cup1", "cup2")[k % 2], rng, max_offset)
                world.apply(Wait(float(rng.uniform(0.0, max_wait))))
                for _ in range(per_placement):
                    (percept,) = world.sense(NoseRequest())
                    rows.append([percept.attributes[a] for a in ATTRIBUTES])
                    cup, d = _nearest_cup(world)
                    labels.append(
                        "coffee" if cup == world.coffee_in else "chocolate"
                    )
                    groups.append(int(world_seed))
                    distances.append(d)
                    times.append(world.time)
    finally:
        world.close()
    return LabelledReadings(
        ATTRIBUTES,
        np.array(rows, dtype=float),
        np.array(labels),
        np.array(groups, dtype=np.int64),
        np.array(distances, dtype=float),
        np.array(times, dtype=float),
    )


def collect_air(
    seed: int,
    worlds: int = 30,
    per_world: int = 4,
    max_wait: float = 30.0,
    noise_scale: float = 1.0,
) -> np.ndarray:
    """Smell clean air (no cup within the nose's reach) in many coffee worlds.

    The readings of a nose with nothing to smell: each world's sensor unit with
    its drift and room humidity, the robot at its start pose, time passing
    between readings. They train the smell model's nothing-to-smell gate.

    Args:
        seed: Seeds the world seeds and the waits.
        worlds: How many worlds (sensor units) to visit.
        per_world: Readings per world.
        max_wait: Up to this much world time passes before each reading (s).
        noise_scale: The worlds' sensor noise scale K (as :func:`collect_readings`).

    Returns:
        (worlds x per_world, C) raw readings, columns as ``ATTRIBUTES``.

    Raises:
        ValueError: On non-positive counts or a negative wait.
        RuntimeError: If a cup is within the nose's reach at the start pose.
    """
    if worlds < 1 or per_world < 1 or max_wait < 0.0:
        raise ValueError(
            f"need worlds >= 1, per_world >= 1 and max_wait >= 0, got "
            f"{worlds}, {per_world}, {max_wait}"
        )
    rng = np.random.default_rng(seed)
    world_seeds = rng.integers(FIRST_WORLD_SEED, 2**31 - 1, size=worlds)
    faults = Faults(noise_scale=noise_scale)
    rows = []
    world = CoffeeWorld(seed=int(world_seeds[0]), faults=faults)
    try:
        for world_seed in world_seeds:
            world.reset(int(world_seed))
            _, d = _nearest_cup(world)
            if d < world.robot_config.nose_range:
                raise RuntimeError(f"world {world_seed}: a cup within the nose's reach")
            for _ in range(per_world):
                world.apply(Wait(float(rng.uniform(0.0, max_wait))))
                (percept,) = world.sense(NoseRequest())
                rows.append([percept.attributes[a] for a in ATTRIBUTES])
    finally:
        world.close()
    return np.array(rows, dtype=float)


def _nearest_cup(world: CoffeeWorld) -> tuple[str, float]:
    """Return the cup nearest the true nose and its distance (evaluator truth)."""
    offset = world.robot_config.nose_offset
    assert offset is not None
    nose = world.true_pose().from_frame(np.array([offset], dtype=float))[0]
    found = {
        cup: float(np.linalg.norm(np.array(world.true_position(cup)) - nose))
        for cup in ("cup1", "cup2")
    }
    cup = min(found, key=found.__getitem__)
    return cup, found[cup]
