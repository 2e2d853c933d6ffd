"""Where a symbol's identity was sensed: its anchor may not leave that place.

A definite description settled by sensing ("the cup of coffee": this cup smelled
of coffee, three readings in a row) holds of the object *at the place sensed*,
not of whatever percept the anchor is on later. After a robot move, Reacquire
predicts the anchor with a wide gate (odometry, change of viewpoint); when the
sensed object is missed in that image, the gate can take the look-alike beside
it, which was never sensed. :class:`SensedPlaces` remembers, per symbol, the
place where its identity was established; each time the resolver resolves the
symbol it refuses an anchor grounded away from it
(:meth:`executor.resolution.resolver.Resolver.resolve`): it looks for the object
at that place in fresh images, and fails the resolution when it is not seen
there.
A symbol whose object the robot moved (grasped, placed) has no sensed place any
more.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import anchoring

#: A percept within this planar distance (m) of the sensed place is the sensed
#: object (look-alikes stand further apart); also what
#: :mod:`executor.verification.search` takes as one object across images.
SAME_PLACE = 0.15

#: Fresh images taken to see the object at its sensed place again.
LOOKS = 3


def near(percept: anchoring.Percept, place: np.ndarray) -> bool:
    """Return True if ``percept`` lies within :data:`SAME_PLACE` of ``place``."""
    here = planar(percept)
    return here is not None and float(np.hypot(*(here - place))) < SAME_PLACE


def planar(percept: anchoring.Percept) -> np.ndarray | None:
    """Return the percept's planar position, or None if it has none.

    >>> p = anchoring.Percept("camera:1", "camera", 0.0, {"position": (1.0, 2.0, 0.8)})
    >>> planar(p).tolist()
    [1.0, 2.0]
    """
    position = percept.position()
    if position is None:
        return None
    return np.asarray(position[:2], dtype=float)


@dataclass
class SensedPlaces:
    """Symbol -> planar place where its identity was sensed (see the module).

    Attributes:
        places: The places, in the world frame of the robot's belief.
        since: When each place was seen (the time of the percept pinned).
    """

    places: dict[str, np.ndarray] = field(default_factory=dict)
    since: dict[str, float] = field(default_factory=dict)

    def pin(self, symbol: str, percept: anchoring.Percept) -> None:
        """Remember that ``symbol`` is the object of ``percept``, where it was sensed.

        The place holds from the percept's time (``since``).
        """
        place = planar(percept)
        if place is not None:
            self.places[symbol] = place
            self.since[symbol] = percept.timestamp

    def forget(self, symbol: str) -> None:
        """The object was moved: its sensed place no longer holds."""
        self.places.pop(symbol, None)
        self.since.pop(symbol, None)

    def at_place(self, symbol: str, percept: anchoring.Percept | None) -> bool:
        """Return True if ``percept`` lies at ``symbol``'s sensed place (or it has none).

        >>> places = SensedPlaces()
        >>> def cup(pid, x, y):
        ...     return anchoring.Percept(pid, "camera", 0.0, {"position": (x, y, 0.8)})
        >>> cup, other = cup("camera:1", 0.83, 0.15), cup("camera:2", 0.92, -0.14)
        >>> places.pin("the-cup", cup)
        >>> places.at_place("the-cup", cup), places.at_place("the-cup", other)
        (True, False)
        >>> places.at_place("another", other)
        True
        """
        place = self.places.get(symbol)
        return place is None or percept is None or near(percept, place)
