"""The library's report figures: the relation net and the holder's variance per book."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np
from matplotlib.figure import Figure

from executor.report.figures import Figures, Records, last_positions, svg_of

if TYPE_CHECKING:
    import worlds


def figures(records: Records, frames: Iterable[worlds.CapturedFrame]) -> Figures:
    """Return the relation net and the holder's variance per book."""
    out: Figures = []
    net = _relation_net(records)
    if net is not None:
        out.append(("library: the relation net", net))
    variances = [r for r in records if r.get("kind") == "holder_variance"]
    if variances:
        out.append(("library: the holder's variance per book", _variance(variances)))
    return out


def _relation_net(records: Records) -> str | None:
    graph = nx.DiGraph()
    for r in records:
        if r.get("kind") == "refine":
            edge = (str(r["reference"]), str(r["target"]))
            data = graph.get_edge_data(*edge, default={"refined": 0, "refused": 0})
            data["refined" if r.get("accepted") else "refused"] += 1
            graph.add_edge(*edge, **data)
        elif r.get("kind") == "anchoring" and r.get("operation") == "relative":
            for other in r.get("related") or ():
                if not graph.has_edge(str(other), str(r["symbol"])):
                    graph.add_edge(str(other), str(r["symbol"]), refined=0, refused=0)
    if not graph.number_of_edges():
        return None
    where = last_positions(records)
    pos = {n: where.get(n, (float(i), 0.0)) for i, n in enumerate(graph.nodes)}
    figure = Figure(figsize=(5.0, 3.6))
    ax = figure.add_subplot()
    nx.draw_networkx(graph, pos, ax=ax, node_color="#90caf9", node_size=900)
    nx.draw_networkx_edge_labels(
        graph,
        pos,
        ax=ax,
        edge_labels={
            e: f"{d['refined']} refined, {d['refused']} refused"
            for e, d in graph.edges.items()
        },
        font_size=8,
    )
    ax.set_title("relation net (last anchored positions, m)")
    ax.set_axis_on()
    ax.tick_params(left=True, bottom=True, labelleft=True, labelbottom=True)
    return svg_of(figure)


def _variance(variances: Records) -> str:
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
    return svg_of(figure)
