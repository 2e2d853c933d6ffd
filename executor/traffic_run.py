"""The traffic scenario's extension of a run: the follow skill, road hooks, metrics.

:class:`TrafficExtension` is what :mod:`executor.runner` asks for when it runs
``traffic``: it builds the executor (with the ``follow`` skill and the road
knowledge installed in the anchoring manager) and, after the run, the extra figures
of the report. The road knowledge (``ROAD_GRAPH``, ``ROADS``) is the scenario's
symbolic side, like its groundings; the evaluator's percept sources are read only
by :meth:`TrafficExtension.results`, after the decisions were made.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import numpy as np

import anchoring
from executor.execute import Executor, SetupError
from executor.skills import SKILLS, Skill
from executor.symbols import SymbolTable
from executor.traffic_follow import Follow, FollowParams, FrameRecord
from executor.traffic_metrics import score
from executor.traffic_roads import BridgeExit, RoadMap, RoadTopology

#: Find: a car's speed is unknown at first sight, but may well be 15 m/s.
FIND = anchoring.FindParams(velocity_std=15.0)
#: Track: a car brakes and swerves (and its visible centroid shifts as the
#: helicopter moves over it) more than a walking-pace object.
TRACK = anchoring.TrackParams(cycle=anchoring.CycleParams(accel_std=3.0))
#: Reacquire: compare colour (saturation, value) with what was perceived before.
#: Hue is left out (red wraps around 0°), and so is size: a car coming out from
#: under the bridge is seen only in part.
REACQUIRE = anchoring.ReacquireParams(
    signature_tolerances={"saturation": 0.1, "value": 0.1}
)


class TrafficExecutor(Executor):
    """An executor whose plans also name road nodes: map symbols, not perceived.

    A node is "anchored" to its coordinates on the road map (a fixed, exact anchor
    that no percept ever updates); every other symbol is anchored as usual.

    Args:
        *args: As :class:`~executor.execute.Executor`.
        places: Node name -> (x, y) on the road map.
        **kwargs: As :class:`~executor.execute.Executor`.
    """

    def __init__(
        self, *args: Any, places: Mapping[str, tuple[float, float]], **kwargs: Any
    ) -> None:
        super().__init__(*args, **kwargs)
        self.places = dict(places)

    def needs_description(self, symbol: str) -> bool:
        """Return whether ``symbol`` is perceived: road nodes are map symbols."""
        return symbol not in self.places

    def anchor(self, symbol: str) -> anchoring.Anchor:
        """Return the map anchor of a road node, or anchor a perceived symbol."""
        if symbol not in self.places:
            return super().anchor(symbol)
        x, y = self.places[symbol]
        now = self.world.time
        return anchoring.Anchor(
            symbol=symbol,
            description=anchoring.describe(("place",), object_type="node"),
            percept=None,
            signature={},
            state=anchoring.SpatialState(
                np.array([x, y, 0.0, 0.0, 0.0, 0.0]), np.zeros((6, 6))
            ),
            time=now,
            time_grounded=now,
            status=anchoring.AnchorStatus.GROUNDED,
            accuracy=1.0,
        )


class TrafficExtension:
    """Build the traffic run's executor and, afterwards, its referential figures.

    Args:
        world: A ``TrafficWorld`` (road graph, frame rate, evaluator's sources).
        mode: The anchoring mode; the follow skill tracks continuously, so only
            ``absolute`` makes sense.
        constraint: Install the road-topology constraint (False: measure what
            happens without it).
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

    def make_executor(self, world: Any, table: SymbolTable, **kwargs: Any) -> Executor:
        """Return the executor with the follow skill and the road hooks installed."""
        skills = {**kwargs.pop("skills", SKILLS), "follow": Skill(self.follow, arity=3)}
        executor = TrafficExecutor(
            world, table, places=self.roads.nodes, skills=skills, **kwargs
        )
        manager = executor.resolver.manager
        # Anchoring reads its configuration on every call; the resolver made the
        # manager with the defaults, so the scenario's knowledge is installed here.
        manager.find_params = FIND
        manager.track_params = TRACK
        manager.reacquire_params = REACQUIRE
        manager.prediction = BridgeExit(self.roads)
        manager.constraints = (RoadTopology(self.roads),) if self.constraint else ()
        manager.subscribe(self._count, kinds=_COUNTED)
        return executor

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
            "referential_correctness": round(s.correctness, 4),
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
