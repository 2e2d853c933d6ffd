"""Beliefs about identity and place have an age: what the robot's own images showed.

An anchor is only as good as its last grounding. Between two head-camera images
the robot sees nothing, and a person may change what its *last look* did not
show (the rule the worlds' disturbances follow, :mod:`worlds.disturbances`):

* the **look** is the set of anchored symbols matched in the head-camera images
  taken since the last *boundary* (a move, a wait or a push of the robot); with
  no image since, the look before stands; a failed acquisition is a look that
  saw nothing;
* at a boundary, every anchored symbol not in the look **may have moved** (or
  been taken away) from then on;
* two look-alikes (symbols the camera cannot tell apart, on two places) both not
  in the look **may have been swapped** from then on; so may one not in the look
  and a look-alike the world model has but the robot has not found yet, when
  the look showed fewer objects of the class away from the anchors than there
  are such look-alikes (where they stand is not known: it may be unseen).

:class:`Unseen` keeps these times; the executor asks before an action that
commits to an identity whether evidence gathered at some time is still good
(:meth:`Unseen.place_unsure_since`, :meth:`Unseen.identity_unsure_since`).
Nothing here reads the world's truth: only what the robot's images showed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

import worlds
from executor.percepts import to_world_frame
from executor.port import WorldPort
from executor.resolution.places import SAME_PLACE
from executor.symbols import SymbolTable, SymbolTableError

#: Whether two symbols are look-alikes on two places (the camera cannot tell them apart).
Alike = Callable[[str, str], bool]

#: Symbol -> how many look-alikes of it no anchor places yet, given the anchored.
Unfound = Callable[[Mapping[str, tuple[str, np.ndarray | None]]], Mapping[str, int]]

#: The commands after which a person may have acted (the robot moved, time passed).
BOUNDARIES = (worlds.MoveTo, worlds.Wait, worlds.UserMoveRobot)

#: A percept this close (m, planar) to an anchor's last estimate is a sighting of
#: it: the person's moves are 5 cm or more, but what matters here is only
#: whether the robot's look showed something where the object was.
SIGHTING_RADIUS = 0.25


@dataclass(slots=True)
class Unseen:
    """When each anchored symbol may have changed place or identity, unseen.

    A look is kept as the places its images showed objects at, per class; at a
    boundary it is matched against the anchors as they are then (a symbol
    anchored after the image, from it, was seen in it too).

    >>> s = Unseen()
    >>> here = {"cup1": ("cup", np.array([0.9, 0.2])), "cup2": ("cup", np.array([0.9, -0.2]))}
    >>> s.saw("cup", [np.array([0.91, 0.21])])      # an image showed cup1 only
    >>> s.boundary(1.0, here, lambda a, b: True)
    >>> s.place_unsure_since("cup2", 0.5), s.place_unsure_since("cup1", 0.5)
    (True, False)
    >>> s.identity_unsure_since("cup2", 0.5)   # cup1 was seen: no swap
    False
    >>> s.saw("cup", [])                       # a failed acquisition: nothing seen
    >>> s.boundary(2.0, here, lambda a, b: True)
    >>> s.identity_unsure_since("cup1", 1.5), s.identity_unsure_since("cup1", 2.5)
    (True, False)
    >>> s.saw("cup", [])                       # cup1 alone, one cup not found yet
    >>> s.boundary(3.0, {"cup1": here["cup1"]}, lambda a, b: True, {"cup1": 1})
    >>> s.identity_unsure_since("cup1", 2.5)
    True
    """

    _look: dict[str, list[np.ndarray]] | None = None
    _looked: bool = False
    _moved: dict[str, float] = field(default_factory=dict)
    _swapped: dict[str, float] = field(default_factory=dict)
    boundaries: int = 0

    def saw(self, category: str, places: Iterable[np.ndarray]) -> None:
        """Note a head-camera image of ``category`` and where it showed objects."""
        if not self._looked:
            self._look, self._looked = {}, True
        assert self._look is not None
        self._look.setdefault(category, []).extend(places)

    def seen(self, category: str, where: np.ndarray | None) -> bool:
        """Return True if the last look showed an object of ``category`` at ``where``."""
        if self._look is None or where is None:
            return False
        return any(
            float(np.hypot(*(q - where))) < SIGHTING_RADIUS
            for q in self._look.get(category, ())
        )

    def boundary(
        self,
        time: float,
        anchored: Mapping[str, tuple[str, np.ndarray | None]],
        alike: Alike,
        unfound: Mapping[str, int] | None = None,
    ) -> None:
        """Note a move, wait or push: what the last look did not show may change.

        Args:
            time: When it ended (world time, s).
            anchored: Symbol -> (class, believed planar position) of each anchor.
            alike: Whether two symbols are look-alikes on two places.
            unfound: Symbol -> how many look-alikes of it the world model has
                that no anchor places yet. An unseen symbol may have been
                swapped with one of them when the look showed fewer objects of
                its class away from every anchor (:meth:`strays`) than that.
        """
        self.boundaries += 1
        unseen = [s for s, (c, where) in anchored.items() if not self.seen(c, where)]
        for symbol in unseen:
            self._moved[symbol] = time
        for i, a in enumerate(unseen):
            for b in unseen[i + 1 :]:
                if alike(a, b):
                    self._swapped[a] = self._swapped[b] = time
        for symbol in unseen:
            count = (unfound or {}).get(symbol, 0)
            if count and count > self.strays(anchored[symbol][0], anchored):
                self._swapped[symbol] = time
        self._looked = False

    def strays(
        self, category: str, anchored: Mapping[str, tuple[str, np.ndarray | None]]
    ) -> int:
        """Return how many objects of ``category`` the last look showed away from every anchor.

        Places within :data:`SIGHTING_RADIUS` of each other (one object in
        several images) count once.

        >>> s = Unseen()
        >>> s.saw("cup", [np.array([0.9, 0.2]), np.array([0.1, 0.5]), np.array([0.12, 0.5])])
        >>> s.strays("cup", {"cup1": ("cup", np.array([0.9, 0.21]))})
        1
        """
        mine = [w for c, w in anchored.values() if c == category and w is not None]
        away: list[np.ndarray] = []
        for q in (self._look or {}).get(category, ()):
            near = mine + away
            if not any(float(np.hypot(*(q - w))) < SIGHTING_RADIUS for w in near):
                away.append(q)
        return len(away)

    def place_unsure_since(self, symbol: str, since: float) -> bool:
        """Return True if ``symbol`` may have been moved or taken away after ``since``."""
        return self._moved.get(symbol, -math.inf) >= since

    def identity_unsure_since(self, symbol: str, since: float) -> bool:
        """Return True if ``symbol`` may have been swapped with a look-alike after ``since``."""
        return self._swapped.get(symbol, -math.inf) >= since

    def moved_now(self, symbol: str, time: float) -> None:
        """Note that ``symbol`` is not where it was believed (a skill found it gone)."""
        self._moved[symbol] = time

    def alias(self, symbol: str, of: str) -> None:
        """Let ``symbol`` (a description bound to a candidate) share ``of``'s times."""
        for times in (self._moved, self._swapped):
            if of in times:
                times[symbol] = max(times.get(symbol, -math.inf), times[of])


class Watch:
    """The world port, watched: what each head-camera image showed, each boundary.

    Every other call passes through unchanged.

    Args:
        world: The world port.
        unseen: Where what was seen is kept.
        anchored: Returns symbol -> (object class, believed planar position)
            of every symbol anchored so far.
        alike: Whether two symbols are look-alikes on two places.
        unfound: Returns, given those, symbol -> how many look-alikes of it
            the world model has that no anchor places yet (none if omitted).
    """

    def __init__(
        self,
        world: WorldPort,
        unseen: Unseen,
        anchored: Callable[[], Mapping[str, tuple[str, np.ndarray | None]]],
        alike: Alike,
        unfound: Unfound | None = None,
    ) -> None:
        self.world = world
        self.counters: worlds.AcquisitionCounter = world.counters
        self.unseen = unseen
        self._anchored = anchored
        self._alike = alike
        self._unfound = unfound

    @property
    def time(self) -> float:
        """Return the world time (s)."""
        return self.world.time

    def pose_belief(self) -> worlds.Pose2D:
        """Return where the robot believes it is."""
        return self.world.pose_belief()

    def __getattr__(self, name: str) -> object:
        """Pass anything else to the world (a test double's own members)."""
        return getattr(self.world, name)

    def apply(self, command: worlds.Command) -> worlds.CommandResult:
        """Carry out a command; after a move, wait or push, note a boundary."""
        result = self.world.apply(command)
        if isinstance(command, BOUNDARIES):
            anchored = self._anchored()
            unfound = None if self._unfound is None else self._unfound(anchored)
            self.unseen.boundary(self.world.time, anchored, self._alike, unfound)
        return result

    def sense(self, request: worlds.SenseRequest) -> tuple[worlds.Percept, ...]:
        """Acquire; a head-camera image notes where it showed objects."""
        percepts = self.world.sense(request)
        if isinstance(request, worlds.CameraRequest):
            pose = self.world.pose_belief()
            self.unseen.saw(
                request.category,
                [
                    to_world_frame(p.position, pose)[:2]
                    for p in percepts
                    if p.position is not None
                ],
            )
        return percepts


def glance(table: SymbolTable, symbol: str, sensed: frozenset[str]) -> frozenset[str]:
    """Return the predicates of ``symbol`` the head camera checks at a glance.

    A predicate grounded on an attribute some skill senses up close (the nose's
    odour, the label reader's label) is not one: it is what tells look-alikes
    apart.
    """
    try:
        description = table.description(symbol)
    except SymbolTableError:
        return frozenset()
    kind = table.types.get(symbol)
    return frozenset(
        p
        for p in description.predicates
        if table.grounding.lookup(p, kind).attribute not in sensed
    )


def look_alikes(
    table: SymbolTable,
    sensed: frozenset[str],
    positions: Mapping[str, tuple[str, np.ndarray | None]],
) -> Alike:
    """Return the test of two symbols being look-alikes on two places.

    Two symbols of one class whose glance predicates (:func:`glance`) are the
    same, anchored more than :data:`~executor.resolution.places.SAME_PLACE`
    apart (two symbols at one place denote one object: a description and the
    candidate it was bound to).
    """

    def alike(a: str, b: str) -> bool:
        (ca, pa), (cb, pb) = positions.get(a, ("", None)), positions.get(b, ("", None))
        if ca != cb or pa is None or pb is None:
            return False
        if float(np.hypot(*(pa - pb))) < SAME_PLACE:
            return False
        return glance(table, a, sensed) == glance(table, b, sensed)

    return alike
