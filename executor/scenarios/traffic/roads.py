"""Symbolic road knowledge for the traffic scenario: the road map, a veto, a prediction.

The world ships its road network as plain data (``ROAD_GRAPH``: nodes, directed
edges labelled with their road, the bridge) and says which road each car drives
(``ROADS``). :class:`RoadMap` turns that into geometry, and two hooks for
``anchoring`` are built on it (seed 001, Section 4.2):

* :class:`RoadTopology`, a Track/Reacquire constraint: "car1 is on the lower road;
  cars change road only at a node two roads share". A percept is placed on a road by
  what the camera measured, never by who produced it: its position must be near the
  road and, when the region is elongated, its long axis must run along the road. A car
  crossing the bridge northward lies along the upper road even where, seen from
  above, it is right over the lower one.
* :class:`BridgeExit`, a Reacquire prediction: a car that went under the bridge
  reappears at the far end of it, in its direction of travel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

import anchoring
from executor.scenarios.traffic.footprint import aspect, numbers


class RoadMapError(ValueError):
    """A road graph that cannot be turned into a road map."""


@dataclass(frozen=True, slots=True)
class Segment:
    """One directed edge of a road, as a straight piece of it.

    Attributes:
        road: The road it belongs to.
        start: Name of the node it leaves.
        end: Name of the node it reaches.
        a: (x, y) of ``start`` (m).
        b: (x, y) of ``end`` (m).
    """

    road: str
    start: str
    end: str
    a: tuple[float, float]
    b: tuple[float, float]

    def __post_init__(self) -> None:
        if math.dist(self.a, self.b) <= 0.0:
            raise RoadMapError(f"edge {self.start}->{self.end} has no length")

    @property
    def length(self) -> float:
        """Return the length of the segment (m)."""
        return math.dist(self.a, self.b)

    @property
    def direction(self) -> np.ndarray:
        """Return the unit vector from ``a`` to ``b``."""
        return (np.array(self.b) - np.array(self.a)) / self.length

    def along(self, xy: np.ndarray) -> float:
        """Return the signed distance of ``xy``'s projection from ``a`` (m)."""
        return float((np.asarray(xy, float)[:2] - np.array(self.a)) @ self.direction)

    def distance(self, xy: np.ndarray) -> float:
        """Return the distance from ``xy`` to the segment (m).

        >>> Segment("r", "p", "q", (0.0, 0.0), (10.0, 0.0)).distance(np.array([12.0, 3.0]))
        3.605551275463989
        """
        s = min(max(self.along(xy), 0.0), self.length)
        closest = np.array(self.a) + s * self.direction
        return float(np.linalg.norm(np.asarray(xy, float)[:2] - closest))

    def point(self, s: float) -> np.ndarray:
        """Return the point ``s`` metres from ``a`` along the segment's line."""
        return np.array(self.a) + s * self.direction

    def heading_deg(self) -> float:
        """Return the segment's direction as an axis in [0, 180) degrees."""
        d = self.direction
        return math.degrees(math.atan2(d[1], d[0])) % 180.0


@dataclass(frozen=True, slots=True)
class Bridge:
    """A road passing over another: the footprint hides the lower road from above.

    Attributes:
        road: The road on the deck.
        over: The road that passes under it.
        x: (min, max) of the footprint (m).
        y: (min, max) of the footprint (m).
    """

    road: str
    over: str
    x: tuple[float, float]
    y: tuple[float, float]

    def hidden_span(self, segment: Segment) -> tuple[float, float] | None:
        """Return the (from, to) distances along ``segment`` under the footprint."""
        d, a = segment.direction, np.array(segment.a)
        lo, hi = -math.inf, math.inf
        for axis, (low, high) in enumerate((self.x, self.y)):
            if abs(d[axis]) < 1e-12:
                if not low <= a[axis] <= high:
                    return None
                continue
            t0, t1 = (low - a[axis]) / d[axis], (high - a[axis]) / d[axis]
            lo, hi = max(lo, min(t0, t1)), min(hi, max(t0, t1))
        lo, hi = max(lo, 0.0), min(hi, segment.length)
        return (lo, hi) if lo < hi else None


def axis_difference(a: float, b: float) -> float:
    """Return the angle (degrees, in [0, 90]) between two axes given mod 180°.

    >>> axis_difference(178.0, 2.0), axis_difference(90.0, 0.0)
    (4.0, 90.0)
    """
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


@dataclass(frozen=True, slots=True)
class RoadMap:
    """The road network and which road each car drives.

    Attributes:
        nodes: Node name -> (x, y) (m).
        segments: The directed edges.
        car_roads: Car symbol -> the road it drives (symbolic knowledge).
        bridges: Where one road passes over another.
    """

    nodes: Mapping[str, tuple[float, float]]
    segments: tuple[Segment, ...]
    car_roads: Mapping[str, str] = field(default_factory=dict)
    bridges: tuple[Bridge, ...] = ()

    def __post_init__(self) -> None:
        roads = self.roads
        for car, road in self.car_roads.items():
            if road not in roads:
                raise RoadMapError(f"car {car!r} drives unknown road {road!r}")
        object.__setattr__(self, "nodes", MappingProxyType(dict(self.nodes)))
        object.__setattr__(self, "car_roads", MappingProxyType(dict(self.car_roads)))

    @classmethod
    def from_graph(
        cls, graph: Mapping[str, Any], car_roads: Mapping[str, str]
    ) -> RoadMap:
        """Return the map of a world's ``ROAD_GRAPH`` and ``ROADS`` tables.

        Raises:
            RoadMapError: If an edge names an unknown node or the tables are malformed.
        """
        try:
            nodes = {
                name: (float(entry["xy"][0]), float(entry["xy"][1]))
                for name, entry in graph["nodes"].items()
            }
            segments = []
            for edge in graph["edges"]:
                start, end = edge["from"], edge["to"]
                for node in (start, end):
                    if node not in nodes:
                        raise RoadMapError(f"edge names unknown node {node!r}")
                segments.append(
                    Segment(edge["road"], start, end, nodes[start], nodes[end])
                )
            bridges = []
            bridge = graph.get("bridge")
            if bridge is not None:
                bridges.append(
                    Bridge(
                        bridge["road"],
                        bridge["over"],
                        (float(bridge["x"][0]), float(bridge["x"][1])),
                        (float(bridge["y"][0]), float(bridge["y"][1])),
                    )
                )
        except (KeyError, TypeError, IndexError) as error:
            raise RoadMapError(f"malformed road graph: {error!r}") from None
        return cls(nodes, tuple(segments), car_roads, tuple(bridges))

    @property
    def roads(self) -> frozenset[str]:
        """Return the names of the roads."""
        return frozenset(s.road for s in self.segments)

    def road_nodes(self, road: str) -> frozenset[str]:
        """Return the nodes on ``road``."""
        return frozenset(
            n for s in self.segments if s.road == road for n in (s.start, s.end)
        )

    def shared_nodes(self, road: str, other: str) -> frozenset[str]:
        """Return the nodes where a car may change from ``road`` to ``other``."""
        return self.road_nodes(road) & self.road_nodes(other)

    def edge(self, start: str, end: str) -> Segment:
        """Return the edge from ``start`` to ``end``.

        Raises:
            RoadMapError: If there is no such edge.
        """
        for segment in self.segments:
            if (segment.start, segment.end) == (start, end):
                return segment
        raise RoadMapError(f"no road from {start!r} to {end!r}")

    def nearest(self, road: str, xy: np.ndarray) -> Segment:
        """Return the segment of ``road`` nearest to ``xy``."""
        return min(self.chain(road), key=lambda s: s.distance(xy))

    def chain(self, road: str) -> tuple[Segment, ...]:
        """Return the segments of ``road`` in driving order (a road is one path).

        Raises:
            RoadMapError: If the road is unknown or its edges do not form one path.
        """
        pieces = [s for s in self.segments if s.road == road]
        if not pieces:
            raise RoadMapError(f"no road {road!r}")
        ends = {s.end for s in pieces}
        starts = [s for s in pieces if s.start not in ends]
        if len(starts) != 1:
            raise RoadMapError(f"road {road!r} is not a single path")
        order = [starts[0]]
        by_start = {s.start: s for s in pieces}
        while order[-1].end in by_start and len(order) < len(pieces):
            order.append(by_start[order[-1].end])
        if len(order) != len(pieces):
            raise RoadMapError(f"road {road!r} is not a single path")
        return tuple(order)

    def along_road(self, road: str, xy: np.ndarray) -> float:
        """Return the distance along ``road`` (from its first node) of ``xy`` (m)."""
        chain = self.chain(road)
        best = min(range(len(chain)), key=lambda i: chain[i].distance(xy))
        return sum(s.length for s in chain[:best]) + chain[best].along(xy)

    def road_point(self, road: str, s: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the point ``s`` metres along ``road`` and the road's direction there.

        Beyond either end the road's end segment is extended.
        """
        chain = self.chain(road)
        for segment in chain[:-1]:
            if s <= segment.length:
                return segment.point(s), segment.direction
            s -= segment.length
        return chain[-1].point(s), chain[-1].direction

    def hidden_spans(self, road: str) -> tuple[tuple[float, float], ...]:
        """Return the (from, to) distances along ``road`` hidden under bridges."""
        spans: list[tuple[float, float]] = []
        offset = 0.0
        for segment in self.chain(road):
            for bridge in self.bridges:
                if bridge.over != road:
                    continue
                span = bridge.hidden_span(segment)
                if span is not None:
                    spans.append((offset + span[0], offset + span[1]))
            offset += segment.length
        merged: list[tuple[float, float]] = []
        for lo, hi in sorted(spans):
            if merged and lo <= merged[-1][1] + 1e-9:
                merged[-1] = (merged[-1][0], max(merged[-1][1], hi))
            else:
                merged.append((lo, hi))
        return tuple(merged)


@dataclass(frozen=True, slots=True)
class RoadTopology:
    """The constraint "a car stays on its road; it changes road only at shared nodes".

    Called as ``constraint(predicted_anchor, percept)``: returns a reason to veto the
    percept for the anchor, or None. A percept is *along* a road when its position is
    within ``lateral_tolerance`` of it and, if the region is elongated (larger image
    extent at least ``min_elongation`` times the smaller), its measured axis is within
    ``axis_tolerance`` of the road's direction; a compact region (a car half hidden)
    gives no axis and is along every road it is near. The percept is vetoed when it is
    along some other road and not along the car's, unless it is within
    ``crossing_radius`` of a node both roads share. A region along the car's road
    and along a road that crosses it at another level (no shared node) is vetoed
    too: there its position cannot say which of the two cars it is. An elongated
    region that lies on the car's road (within ``lateral_tolerance``) but whose long
    axis crosses it is vetoed as well, away from a node where the car may be
    turning onto another road: a car on its road lies along it. Cars the map does not place on a
    road, and percepts farther than ``lateral_tolerance`` from every road, are never
    vetoed: the knowledge says nothing about them (a monocular placement error can
    put the car itself there).

    Attributes:
        roads: The road map.
        lateral_tolerance: Half a road's width plus the monocular placement error (m).
        axis_tolerance: Largest angle between a car's axis and its road (degrees).
        min_elongation: Aspect ratio from which a region's axis is trusted.
        crossing_radius: How near a shared node a car may be changing road (m).
    """

    roads: RoadMap
    lateral_tolerance: float = 4.0
    axis_tolerance: float = 30.0
    min_elongation: float = 1.5
    crossing_radius: float = 8.0

    def __post_init__(self) -> None:
        for name in ("lateral_tolerance", "crossing_radius", "min_elongation"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        if not 0.0 < self.axis_tolerance < 90.0:
            raise ValueError(
                f"axis_tolerance must be in (0, 90), got {self.axis_tolerance}"
            )

    def along(self, percept: anchoring.Percept) -> frozenset[str]:
        """Return the roads the percept lies along (from its measured attributes)."""
        position = percept.position()
        if position is None:
            return frozenset()
        axis = _axis(percept, self.min_elongation)
        found = set()
        for road in self.roads.roads:
            segment = self.roads.nearest(road, position)
            if segment.distance(position) > self.lateral_tolerance:
                continue
            if axis is not None and (
                axis_difference(axis, segment.heading_deg()) > self.axis_tolerance
            ):
                continue
            found.add(road)
        return frozenset(found)

    def __call__(
        self, anchor: anchoring.Anchor, percept: anchoring.Percept
    ) -> str | None:
        """Return why ``percept`` cannot be ``anchor``'s car, or None if it may be."""
        road = self.roads.car_roads.get(anchor.symbol)
        if road is None:
            return None
        along = self.along(percept)
        others = sorted(along - {road})
        if not along:
            return self._across(anchor.symbol, road, percept)
        if not others:
            return None
        position = percept.position()
        assert position is not None  # along() is empty without a position
        if road in along:
            return self._crossing(anchor.symbol, road, others, position)
        for other in others:
            for node in self.roads.shared_nodes(road, other):
                if (
                    math.dist(self.roads.nodes[node], position[:2])
                    <= self.crossing_radius
                ):
                    return None
        axis = _axis(percept, self.min_elongation)
        seen = "" if axis is None else f", axis {axis:.0f}°"
        own = self.roads.nearest(road, position).heading_deg()
        return (
            f"{anchor.symbol} is on the {road} road (running at {own:.0f}°); this car "
            f"lies along the {others[0]} road{seen}, and cars change road only at "
            "shared nodes"
        )

    def _across(self, symbol: str, road: str, percept: anchoring.Percept) -> str | None:
        """Veto a region on the car's road whose long axis crosses the road.

        Called for a percept along no road. It is vetoed when it lies within
        ``lateral_tolerance`` of the car's road, gives an axis, and is not within
        ``crossing_radius`` of a node the road shares with another (where the car
        may be turning onto it).
        """
        position = percept.position()
        axis = _axis(percept, self.min_elongation)
        if position is None or axis is None:
            return None
        segment = self.roads.nearest(road, position)
        if segment.distance(position) > self.lateral_tolerance:
            return None
        for other in self.roads.roads - {road}:
            for node in self.roads.shared_nodes(road, other):
                if (
                    math.dist(self.roads.nodes[node], position[:2])
                    <= self.crossing_radius
                ):
                    return None
        return (
            f"{symbol} is on the {road} road (running at {segment.heading_deg():.0f}°); "
            f"this region lies across it (axis {axis:.0f}°), and a car on its road "
            "lies along it"
        )

    def _crossing(
        self, symbol: str, road: str, others: list[str], position: np.ndarray
    ) -> str | None:
        """Veto a region along the car's road and a road crossing it at another level.

        Where two roads cross with no shared node (one over the other), a region
        that gives no axis lies along both, and its position cannot say whose car
        it is: the car on the bridge passes right above the one under it. Such a
        region is refused; the car's anchor is predicted through the crossing
        (:class:`BridgeExit`) and taken up again beyond it. Near a node the roads
        share, the car may be changing road, and nothing is refused.
        """
        for other in others:
            if self.roads.shared_nodes(road, other):
                return None
        return (
            f"{symbol} is on the {road} road; this region (no axis) lies where the "
            f"{others[0]} road crosses it at another level, so it may be either "
            "road's car"
        )


def _axis(percept: anchoring.Percept, min_elongation: float) -> float | None:
    """Return the percept's long axis (deg mod 180) if its region is elongated."""
    found = numbers(percept, ("yaw", "width", "height"))
    if found is None:
        return None
    yaw, width, height = found
    ratio = aspect(width, height)
    if ratio is None or ratio < min_elongation:
        return None
    return yaw % 180.0


@dataclass(frozen=True, slots=True)
class BridgeExit:
    """The prediction "a car that went under the bridge reappears at its far end".

    Called as ``prediction(anchor, elapsed)`` by Reacquire. For a car the map places
    on a road that passes under a bridge, whose estimate lies within the hidden span
    (the footprint, widened by half the car's remembered size), it predicts the car's
    centre where the car is wholly out at the far end, in the direction of travel
    along the road: mean on the road, ``along_sd`` along it, ``across_sd`` across.
    Once the car has been unseen for ``patience`` times the time it takes to pass
    the span at its estimated speed (and at least ``min_speed``), the prediction is
    withdrawn (None) and the motion model takes over again.

    Attributes:
        roads: The road map.
        along_sd: Standard deviation along the road (m).
        across_sd: Standard deviation across the road (m).
        patience: Unseen time allowed, in multiples of the passing time.
        min_speed: Speed assumed for a car whose estimated speed is lower (m/s).
    """

    roads: RoadMap
    along_sd: float = 2.0
    across_sd: float = 1.0
    patience: float = 2.0
    min_speed: float = 1.0

    def __post_init__(self) -> None:
        for name in ("along_sd", "across_sd", "patience", "min_speed"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")

    def far_end(
        self, anchor: anchoring.Anchor
    ) -> tuple[np.ndarray, np.ndarray, float] | None:
        """Return where the car comes out, the road's direction there, the span length.

        None if the map places the car on no road, or its estimate is not within a
        hidden span (widened by half the car's remembered size).
        """
        road = self.roads.car_roads.get(anchor.symbol)
        state = anchor.state
        if road is None or state is None:
            return None
        position = state.position
        direction = self.roads.nearest(road, position).direction
        forward = float(state.velocity[:2] @ direction) >= 0.0
        half = 0.5 * _size(anchor)
        s = self.roads.along_road(road, position)
        for lo, hi in self.roads.hidden_spans(road):
            lo, hi = lo - half, hi + half
            if lo - 1e-6 <= s <= hi + 1e-6:
                point, there = self.roads.road_point(road, hi if forward else lo)
                return point, there, hi - lo
        return None

    def __call__(
        self, anchor: anchoring.Anchor, elapsed: float
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Return the predicted position (mean, covariance), or None to keep motion."""
        found = self.far_end(anchor)
        if found is None:
            return None
        point, d, span = found
        assert anchor.state is not None
        speed = max(float(np.linalg.norm(anchor.state.velocity[:2])), self.min_speed)
        unseen = anchor.time + elapsed - anchor.time_grounded
        if unseen > self.patience * span / speed:
            return None
        rotation = np.array([[d[0], -d[1]], [d[1], d[0]]])
        planar = rotation @ np.diag([self.along_sd**2, self.across_sd**2]) @ rotation.T
        dim = anchor.state.dim
        mean = np.array(anchor.state.position, dtype=float)
        mean[:2] = point
        cov = np.array(anchor.state.position_cov, dtype=float)
        cov[:2, :] = 0.0
        cov[:, :2] = 0.0
        cov[:2, :2] = planar
        return mean[:dim], (cov + cov.T)[:dim, :dim] / 2.0


def _size(anchor: anchoring.Anchor) -> float:
    value = anchor.signature.get("size")
    return float(value) if isinstance(value, (int, float)) else 0.0
