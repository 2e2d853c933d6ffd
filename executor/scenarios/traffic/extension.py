"""The traffic scenario's extension of a run: the follow skill, road knowledge, metrics.

:class:`TrafficExtension` is what :mod:`executor.runner` builds when it runs
``traffic``: from the world's road graph it makes the ``follow`` skill, the road
nodes as map symbols, and the anchoring hooks (the road-topology and footprint
constraints, the bridge-exit prediction, an observer counting vetoes and
reacquisitions), all given to the executor at construction; after the run, the
extra figures of the report.
The road knowledge (``ROAD_GRAPH``, ``ROADS``) is the scenario's symbolic side, like
its groundings; the evaluator's percept sources are read only by
:meth:`TrafficExtension.results`, after the decisions were made.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import replace
from typing import Any

import anchoring
from executor.configuration import AnchoringConfig
from executor.errors import SetupError
from executor.scenarios.traffic.follow import Follow, FollowParams, FrameRecord
from executor.scenarios.traffic.footprint import WholeFootprint
from executor.scenarios.traffic.metrics import score
from executor.scenarios.traffic.roads import BridgeExit, RoadMap, RoadTopology
from executor.skills import Skill

#: A rival percept in Track's gate scoring this fraction of the best makes a frame
#: ambiguous (see :attr:`anchoring.CycleParams.ambiguity`).
AMBIGUITY = 0.5

#: Seconds of prediction only (three frames at 10 Hz) after which a Track hit
#: must be confirmed 2 of 3 before it grounds car1
#: (:attr:`anchoring.TrackParams.reconfirm_after`).
RECONFIRM_AFTER = 0.3

#: The traffic scenario's anchoring parameters (the road hooks, which need the
#: world's road graph, are added by :meth:`TrafficExtension.anchoring_config`).
ANCHORING = AnchoringConfig(
    # Find: a car's speed is unknown at first sight, but may well be 15 m/s.
    find=anchoring.FindParams(velocity_std=15.0),
    # Track: a car brakes and swerves (and its visible centroid shifts as the
    # helicopter moves over it) more than a walking-pace object. Two percepts in
    # the gate that score alike (a false positive beside the car) make the frame
    # ambiguous: the anchor is predicted through it rather than choose.
    # A hit after the anchor has coasted RECONFIRM_AFTER is confirmed as a
    # reacquisition is (a false positive in the grown gate, no rival beside it).
    track=anchoring.TrackParams(
        cycle=anchoring.CycleParams(accel_std=3.0, ambiguity=AMBIGUITY),
        reconfirm_after=RECONFIRM_AFTER,
    ),
    # Reacquire: compare colour (saturation, value) with what was perceived
    # before. Hue is left out (red wraps around 0°), and so is size: a car coming
    # out from under the bridge is seen only in part. A reacquisition is
    # confirmed in 2 of 3 consecutive frames before it grounds the anchor: a
    # false positive is not there again where it predicts its object.
    reacquire=anchoring.ReacquireParams(
        signature_tolerances={"saturation": 0.1, "value": 0.1},
        confirmation=anchoring.Confirmation(hits=2, frames=3),
    ),
)


class TrafficExtension:
    """The traffic run's skill, map symbols and anchoring hooks; its figures after.

    Args:
        world: A ``TrafficWorld`` (road graph, frame rate, evaluator's sources).
        mode: The anchoring mode; the follow skill tracks continuously, so only
            ``absolute`` makes sense.
        constraint: Install the road-topology and footprint constraints
            (False: measure what happens without them).
        target: The car the task follows.

    Raises:
        SetupError: For a mode other than ``absolute``.
    """

    def __init__(
        self,
        world: Any,
        *,
        mode: str = "absolute",
        constraint: bool = True,
        target: str = "car1",
    ) -> None:
        if mode != "absolute":
            raise SetupError(
                f"traffic runs in absolute mode only (the follow skill tracks the car "
                f"every frame), not {mode!r}"
            )
        from worlds.traffic import ROADS

        self.world = world
        self.constraint = constraint
        self.target = target
        self.roads = RoadMap.from_graph(world.road_graph(), ROADS)
        self.frames: list[FrameRecord] = []
        self.vetoed = 0
        self.reacquired = 0
        period = 1.0 / float(world.frame_rate)
        self.follow = Follow(
            self.roads,
            FollowParams(frame_period=period, max_speed=world.robot_config.speed),
            on_frame=self.frames.append,
        )

    @property
    def skills(self) -> Mapping[str, Skill]:
        """Return the skills the scenario adds: ``follow ?car ?from ?to``."""
        return {"follow": Skill(self.follow, arity=3, tracks=True)}

    @property
    def map_symbols(self) -> Mapping[str, tuple[float, float]]:
        """Return the road nodes: anchored to their coordinates, never perceived."""
        return self.roads.nodes

    def anchoring_config(self, base: AnchoringConfig) -> AnchoringConfig:
        """Return ``base`` with the road hooks and the event counter added."""
        return replace(
            base,
            prediction=BridgeExit(self.roads),
            constraints=(
                (RoadTopology(self.roads), WholeFootprint(self.roads.car_roads))
                if self.constraint
                else ()
            ),
            observers=(*base.observers, (self._count, _COUNTED)),
        )

    def _count(self, event: anchoring.AnchorEvent) -> None:
        if event.symbol != self.target:
            return
        if event.kind is anchoring.EventKind.VETOED:
            self.vetoed += 1
        else:
            self.reacquired += 1

    def results(self) -> dict[str, Any]:
        """Return the extra report keys, scored against the world's percept sources."""
        s = score(self.frames, self.world.percept_source, self.target)
        return {
            "constraint": self.constraint,
            "frames": s.frames,
            # None: no frame followed, the correctness is undefined.
            "referential_correctness": (
                None if s.correctness is None else round(s.correctness, 4)
            ),
            "wrong_switches": s.wrong_switches,
            "wrong_frames": s.wrong_frames,
            "first_wrong_by": s.first_wrong_by,
            "vetoed": self.vetoed,
            "reacquired": self.reacquired,
            "predicted_frames": sum(f.used is None for f in self.frames),
        }


_COUNTED: Collection[anchoring.EventKind] = (
    anchoring.EventKind.VETOED,
    anchoring.EventKind.REACQUIRED,
)
