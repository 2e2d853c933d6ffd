"""The anchoring configuration of a run, given to the executor at construction.

A scenario's Find / Track / Reacquire parameters, its symbolic constraints and
prediction, the retries of a failed head-camera acquisition and the observers of
anchoring events all reach the anchoring manager through its constructor (the
resolver makes it from an :class:`AnchoringConfig`); nothing is assigned into a
built manager.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass

import anchoring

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
