"""The anchoring configuration of a run, given to the executor at construction.

A scenario's Find / Track / Reacquire parameters, its symbolic constraints and
prediction, the retries of a failed head-camera acquisition and the observers of
anchoring events all reach the anchoring manager through its constructor (the
resolver makes it from an :class:`AnchoringConfig`); nothing is assigned into a
built manager.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import anchoring


@dataclass(frozen=True, slots=True)
class SearchParams:
    """How a symbol without an expected position is looked for (:mod:`executor.resolution.explore`).

    Attributes:
        turn_deg: Heading step (degrees) of a look around.
        field_deg: The head camera's horizontal field of view (degrees): the
            default camera's 60 degrees vertical at 4:3.
        near_m: Nearest distance (m) an image is taken to cover (the camera
            looks down from 1.2 m).
        range_m: Farthest distance (m) an image is taken to cover: a 12 cm box
            is still some 25 pixels at 4 m.
        hop_m: How far (m) the robot drives to a new viewpoint.
        area_m: Radius (m) of the disc searched, around where the search began.
        cell_m: Side (m) of the coverage grid's cells.
        images: Head-camera images a search takes at most.
        moves: Drives to new viewpoints a search makes at most.

    Raises:
        ValueError: On a non-positive length or angle, ``near_m >= range_m``,
            or a negative budget.

    >>> SearchParams().headings(0.0)[:3]
    [60.0, -60.0, 120.0]
    """

    turn_deg: float = 60.0
    field_deg: float = 75.0
    near_m: float = 0.4
    range_m: float = 4.0
    hop_m: float = 1.5
    area_m: float = 4.0
    cell_m: float = 0.25
    images: int = 12
    moves: int = 2

    def __post_init__(self) -> None:
        lengths = (
            self.turn_deg,
            self.field_deg,
            self.range_m,
            self.hop_m,
            self.area_m,
            self.cell_m,
        )
        if not all(math.isfinite(v) and v > 0.0 for v in lengths):
            raise ValueError(f"search lengths and angles must be > 0: {lengths}")
        if not 0.0 <= self.near_m < self.range_m:
            raise ValueError(
                f"search needs 0 <= near_m < range_m, got {self.near_m, self.range_m}"
            )
        if self.images < 0 or self.moves < 0:
            raise ValueError(f"search budgets must be >= 0: {self.images, self.moves}")

    def headings(self, yaw_deg: float) -> list[float]:
        """Return the headings (degrees) of a look around from ``yaw_deg``, nearest first.

        Alternately left and right of the current heading, one ``turn_deg`` step
        further each pair, until the circle is covered (the heading itself is
        not repeated).
        """
        steps = max(int(math.ceil(360.0 / self.turn_deg)), 1)
        out: list[float] = []
        for k in range(1, steps):
            for sign in (1.0, -1.0):
                offset = sign * k * self.turn_deg
                if abs(offset) >= 360.0 - 1e-9 or len(out) >= steps - 1:
                    continue
                if any(abs(math.remainder(offset - o, 360.0)) < 1e-6 for o in out):
                    continue
                out.append(yaw_deg + offset)
        return out


#: An observer of anchoring events: (callback, the kinds it wants or None for all).
Observer = tuple[
    Callable[[anchoring.AnchorEvent], None], Collection[anchoring.EventKind] | None
]


@dataclass(frozen=True, slots=True)
class AnchoringConfig:
    """How a run anchors its symbols.

    Attributes:
        find: Configuration of Find (None: the anchoring default).
        track: Configuration of Track.
        reacquire: Configuration of Reacquire (its remembered-signature
            tolerances among others).
        constraints: Symbolic constraints consulted by Track and Reacquire.
        prediction: Symbolic prediction hook consulted by Reacquire.
        retries: Head-camera acquisitions repeated after one returned nothing (a
            failed detection), before the resolver works with the empty image.
        observers: Called on anchoring events, after the resolver's own
            bookkeeping (e.g. a scenario's counters).
        odometry: Per-move deviation of the robot's believed pose (m, rad), by
            which ``--mode accuracy`` grows an earlier epoch's pose (default: the
            resolver's ``MOVED_STD`` of 0.1 m, no heading term).
        search: How a symbol out of view with no expected position is looked
            for: around, then from elsewhere, within a budget
            (:class:`SearchParams`; see :mod:`executor.resolution.explore`).

    Raises:
        ValueError: If ``retries`` is negative or a deviation is negative.

    >>> AnchoringConfig(retries=2).retries
    2
    """

    find: anchoring.FindParams | None = None
    track: anchoring.TrackParams | None = None
    reacquire: anchoring.ReacquireParams | None = None
    constraints: Sequence[anchoring.Constraint] = ()
    prediction: anchoring.SymbolicPrediction | None = None
    retries: int = 0
    observers: Sequence[Observer] = ()
    odometry: tuple[float, float] = (0.1, 0.0)
    search: SearchParams = SearchParams()

    def __post_init__(self) -> None:
        if self.retries < 0:
            raise ValueError(f"retries must be >= 0, got {self.retries}")
        if len(self.odometry) != 2 or not all(v >= 0.0 for v in self.odometry):
            raise ValueError(f"odometry must be two deviations >= 0, {self.odometry}")
        object.__setattr__(self, "constraints", tuple(self.constraints))
        object.__setattr__(self, "observers", tuple(self.observers))

    def manager(self, grounding: anchoring.Grounding) -> anchoring.Anchoring:
        """Return a fresh anchoring manager made with this configuration.

        The observers are not subscribed yet (see :meth:`subscribe`): the
        resolver subscribes its own bookkeeping first.
        """
        return anchoring.Anchoring(
            grounding,
            find_params=self.find,
            track_params=self.track,
            reacquire_params=self.reacquire,
            constraints=self.constraints,
            prediction=self.prediction,
        )

    def subscribe(self, manager: anchoring.Anchoring) -> None:
        """Subscribe the observers to ``manager``'s events."""
        for callback, kinds in self.observers:
            manager.subscribe(callback, kinds=kinds)
