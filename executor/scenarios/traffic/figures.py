"""The traffic report figure: the road map, car1's track, the vetoes, every car seen."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from executor.percepts import to_world_frame
from executor.report.figures import Figures, Records, points_of, svg_of
from executor.scenarios.traffic.roads import RoadMap

if TYPE_CHECKING:
    import worlds

#: Anchoring operation -> (marker, colour) on the map.
MARKERS = {
    "tracked": (".", "#1565c0"),
    "predicted": ("+", "#9e9e9e"),
    "reacquired": ("D", "#6a1b9a"),
    "found": ("s", "#2e7d32"),
    "vetoed": ("x", "#c62828"),
}


def figures(records: Records, frames: Iterable[worlds.CapturedFrame]) -> Figures:
    """Return the road map with the tracked car, the vetoes and every car seen.

    The roads are the executor's symbolic knowledge (the world's road graph);
    the cars are where the percepts and anchors placed them, believed frame.
    """
    from worlds.traffic import ROAD_GRAPH, ROADS

    roads = RoadMap.from_graph(ROAD_GRAPH, ROADS)
    figure = Figure(figsize=(7.0, 6.0))
    ax = figure.add_subplot()
    colours = {"lower": "#757575", "upper": "#a1887f"}
    for segment in roads.segments:
        (ax_, ay), (bx, by) = segment.a, segment.b
        colour = colours.get(segment.road, "#999")
        ax.plot([ax_, bx], [ay, by], "-", lw=6, alpha=0.5, color=colour)
    for name, (x, y) in roads.nodes.items():
        ax.annotate(name, (x, y), fontsize=7, color="#555")
    seen = [
        to_world_frame(p.position, f.believed_pose)[:2]
        for f in frames
        if f.sensor == "camera"
        for p in f.percepts
    ]
    if seen:
        xy = np.array(seen)
        ax.scatter(
            xy[:, 0], xy[:, 1], s=6, color="#bdbdbd", label="every car percept (both)"
        )
    for operation, (marker, colour) in MARKERS.items():
        points = points_of(records, operation)
        if points:
            xy = np.array(points)
            ax.scatter(
                xy[:, 0],
                xy[:, 1],
                marker=marker,
                color=colour,
                s=24,
                label=f"{operation} ({len(points)})",
            )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, believed frame)")
    ax.set_ylabel("y (m)")
    ax.set_title("road map: the tracked car, the vetoes, every car seen")
    ax.legend(fontsize=7, loc="upper right")
    return [("traffic: the road map", svg_of(figure))]
