"""Scenario figures for the report: matplotlib drawings returned as inline SVG.

One function a scenario, registered in :data:`FIGURES`; each takes the trace
records and the run's images and returns ``(caption, svg)`` pairs. Everything is
drawn from what the run recorded or perceived (anchors, relations, percepts in
the believed frame, nose readings); the road map is the executor's own symbolic
knowledge of the roads.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import networkx as nx
import numpy as np
from matplotlib.figure import Figure

import worlds
from executor.percepts import to_world_frame
from executor.traffic_roads import RoadMap

Records = Sequence[Mapping[str, Any]]
Figures = list[tuple[str, str]]


def svg_of(figure: Figure) -> str:
    """Return a matplotlib figure as an SVG string (its XML header removed)."""
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", bbox_inches="tight")
    text = buffer.getvalue()
    return text[text.index("<svg") :]


def _last_positions(records: Records) -> dict[str, tuple[float, float]]:
    """Return each symbol's last anchored (x, y), believed frame."""
    out: dict[str, tuple[float, float]] = {}
    for r in records:
        if r.get("kind") == "anchoring" and r.get("position") is not None:
            out[str(r["symbol"])] = (float(r["position"][0]), float(r["position"][1]))
    return out


def library(records: Records, frames: Iterable[worlds.CapturedFrame]) -> Figures:
    """Return the relation net and the holder's variance per book."""
    figures: Figures = []
    refines = [r for r in records if r.get("kind") == "refine"]
    if refines:
        graph = nx.DiGraph()
        for r in refines:
            edge = (str(r["reference"]), str(r["target"]))
            data = graph.get_edge_data(*edge, default={"accepted": 0, "refused": 0})
            data["accepted" if r.get("accepted") else "refused"] += 1
            graph.add_edge(*edge, **data)
        where = _last_positions(records)
        pos = {n: where.get(n, (float(i), 0.0)) for i, n in enumerate(graph.nodes)}
        figure = Figure(figsize=(5.0, 3.6))
        ax = figure.add_subplot()
        nx.draw_networkx(graph, pos, ax=ax, node_color="#90caf9", node_size=900)
        nx.draw_networkx_edge_labels(
            graph,
            pos,
            ax=ax,
            edge_labels={
                e: f"{d['accepted']} refined, {d['refused']} refused"
                for e, d in graph.edges.items()
            },
            font_size=8,
        )
        ax.set_title("relation net (last anchored positions, m)")
        ax.set_axis_on()
        ax.tick_params(left=True, bottom=True, labelleft=True, labelbottom=True)
        figures.append(("library: the relation net", svg_of(figure)))
    variances = [r for r in records if r.get("kind") == "holder_variance"]
    if variances:
        figure = Figure(figsize=(7.0, 3.2))
        ax = figure.add_subplot()
        books = [str(r["book"]) for r in variances]
        x = np.arange(len(books))
        for k, axis in enumerate("xy"):
            ax.plot(x, [r["variance"][k] for r in variances], "o-", label=f"σ² {axis}")
        for i, r in enumerate(variances):
            if r.get("source") == "relation":
                ax.axvspan(i - 0.4, i + 0.4, color="#e0f7fa", zorder=0)
        ax.set_yscale("log")
        ax.set_xticks(x, books, rotation=60, fontsize=7)
        ax.set_ylabel("holder variance (m²)")
        ax.set_title("holder variance per book (shaded: through the relation)")
        ax.legend()
        figures.append(("library: the holder's variance per book", svg_of(figure)))
    return figures


def traffic(records: Records, frames: Iterable[worlds.CapturedFrame]) -> Figures:
    """Return the road map with car1's track, the vetoes and every car seen."""
    from worlds.traffic import ROAD_GRAPH, ROADS

    roads = RoadMap.from_graph(ROAD_GRAPH, ROADS)
    figure = Figure(figsize=(7.0, 6.0))
    ax = figure.add_subplot()
    colours = {"lower": "#757575", "upper": "#a1887f"}
    for segment in roads.segments:
        (ax_, ay), (bx, by) = segment.a, segment.b
        ax.plot(
            [ax_, bx],
            [ay, by],
            "-",
            lw=6,
            alpha=0.5,
            color=colours.get(segment.road, "#999"),
        )
    for name, (nx_, ny) in roads.nodes.items():
        ax.annotate(name, (nx_, ny), fontsize=7, color="#555")
    seen = []
    for frame in frames:
        if frame.sensor != "camera":
            continue
        for percept in frame.percepts:
            seen.append(to_world_frame(percept.position, frame.believed_pose)[:2])
    if seen:
        xy = np.array(seen)
        ax.scatter(
            xy[:, 0],
            xy[:, 1],
            s=6,
            color="#bdbdbd",
            label="every car percept (both cars)",
        )
    for operation, marker, colour in (
        ("tracked", ".", "#1565c0"),
        ("predicted", "+", "#9e9e9e"),
        ("reacquired", "D", "#6a1b9a"),
        ("found", "s", "#2e7d32"),
        ("vetoed", "x", "#c62828"),
    ):
        points = [
            r["position"][:2]
            for r in records
            if r.get("kind") == "anchoring"
            and r.get("operation") == operation
            and r.get("position") is not None
        ]
        if points:
            xy = np.array(points, dtype=float)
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


def coffee(records: Records, frames: Iterable[worlds.CapturedFrame]) -> Figures:
    """Return the electronic nose's readings, one group of bars a reading."""
    readings = [
        r
        for r in records
        if r.get("kind") == "acquisition"
        and r.get("sensor") == "nose"
        and r.get("reading")
    ]
    if not readings:
        return []
    channels = sorted({k for r in readings for k in r["reading"]})
    figure = Figure(figsize=(6.0, 3.0))
    ax = figure.add_subplot()
    width = 0.8 / len(readings)
    x = np.arange(len(channels))
    for i, r in enumerate(readings):
        ax.bar(
            x + i * width,
            [r["reading"].get(c, 0.0) for c in channels],
            width,
            label=f"t={r['time']:.2f} s",
        )
    ax.set_xticks(x + 0.4 - width / 2, channels)
    ax.set_ylabel("sensor response")
    ax.set_title("electronic-nose readings")
    ax.legend(fontsize=8)
    return [("coffee: the smell readings", svg_of(figure))]


#: Scenario name -> its figures.
FIGURES: dict[str, Callable[[Records, Iterable[worlds.CapturedFrame]], Figures]] = {
    "library": library,
    "traffic": traffic,
    "coffee": coffee,
}
