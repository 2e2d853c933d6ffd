"""What the follow skill saw on a car's road and did not take for the car.

A follow that loses its car may only say the car is gone when its own images
hold nothing that could be it. :class:`Sightings` keeps, per car, the car
percepts seen on the car's road since its anchor was last grounded that the
anchor did not take (a constraint vetoed them, or Track did not match them), so
that the failure can say where a car was seen recently instead. It is runtime state of
one run, kept across the follow actions and replans of that run.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import anchoring
from executor.scenarios.traffic.roads import RoadMap

#: Why a percept was not taken when no constraint vetoed it.
UNMATCHED = "not matched to its anchor"


@dataclass(frozen=True, slots=True)
class Sighting:
    """A car percept on the followed car's road that its anchor did not take.

    Attributes:
        time: When the image was taken (world seconds).
        position: Its measured (x, y) in the believed frame (m).
        why: The veto's reason, or :data:`UNMATCHED`.

    Raises:
        ValueError: If the time or the position is not finite, or ``why`` is empty.

    >>> Sighting(2.4, (-19.1, -0.4), UNMATCHED).why
    'not matched to its anchor'
    """

    time: float
    position: tuple[float, float]
    why: str

    def __post_init__(self) -> None:
        if not all(map(math.isfinite, (self.time, *self.position))):
            raise ValueError("a sighting's time and position must be finite")
        if not self.why:
            raise ValueError("a sighting says why it was not taken")


def on_road(
    roads: RoadMap,
    road: str,
    percepts: Sequence[anchoring.Percept],
    used: str | None,
    vetoes: Mapping[str, str],
    time: float,
    reach: float,
) -> tuple[Sighting, ...]:
    """Return the percepts of one image on ``road`` that were not used.

    A percept is on the road when it is within ``reach`` of it and no nearer to
    another road: generous on purpose (the odometry frame drifts from the map),
    since such a sighting only stops the follow from saying the car is gone.

    Args:
        roads: The road map.
        road: The followed car's road.
        percepts: The image's percepts.
        used: Id of the percept the anchor was updated with, or None.
        vetoes: Percept id -> the reason a constraint refused it to the anchor.
        time: The image's time.
        reach: How far from the road a sighting may lie (m).
    """
    found = []
    for percept in percepts:
        position = percept.position()
        if percept.id == used or position is None:
            continue
        own = roads.nearest(road, position).distance(position)
        others = (
            roads.nearest(other, position).distance(position)
            for other in roads.roads - {road}
        )
        if own > reach or any(d < own for d in others):
            continue
        xy = (float(position[0]), float(position[1]))
        found.append(Sighting(time, xy, vetoes.get(percept.id, UNMATCHED)))
    return tuple(found)


class Sightings:
    """Per car: the sightings since its anchor was last grounded (runtime state)."""

    def __init__(self) -> None:
        self._by_car: dict[str, tuple[float, list[Sighting]]] = {}

    def note(self, car: str, grounded_at: float, sightings: Iterable[Sighting]) -> None:
        """Add an image's sightings; those from before ``grounded_at`` are dropped."""
        since, kept = self._by_car.get(car, (grounded_at, []))
        if since != grounded_at:
            kept = []
        kept.extend(sightings)
        self._by_car[car] = (grounded_at, kept)

    def since(
        self, car: str, grounded_at: float, after: float = -math.inf
    ) -> tuple[Sighting, ...]:
        """Return the sightings of ``car`` since its anchor was grounded then.

        Only those later than ``after`` are returned (the recent ones).
        """
        since, kept = self._by_car.get(car, (grounded_at, []))
        if since != grounded_at:
            return ()
        return tuple(s for s in kept if s.time > after)


def account(car: str, sightings: Sequence[Sighting]) -> str:
    """Return what a lost car's failure says of the sightings ("" for none).

    >>> text = account("car1", [Sighting(2.4, (-19.06, -0.43), UNMATCHED)])
    >>> text[:47]
    '; 1 car percept was seen on its road since, not'
    >>> text[text.index("the latest"):]
    'the latest at (-19.1, -0.4), t 2.40 s (not matched to its anchor)'
    """
    if not sightings:
        return ""
    last = max(sightings, key=lambda s: s.time)
    n = len(sightings)
    return (
        f"; {n} car percept{'s were' if n > 1 else ' was'} seen on its road since, "
        f"not taken for {car}: the latest at ({last.position[0]:.1f}, "
        f"{last.position[1]:.1f}), t {last.time:.2f} s ({last.why})"
    )
