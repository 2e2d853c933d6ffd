"""The coffee report figure: the electronic nose's readings."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from executor.report.figures import Figures, Records, svg_of

if TYPE_CHECKING:
    import worlds


def figures(records: Records, frames: Iterable[worlds.CapturedFrame]) -> Figures:
    """Return the nose's readings, one group of bars a reading."""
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
        values = [r["reading"].get(c, 0.0) for c in channels]
        ax.bar(x + i * width, values, width, label=f"t={r['time']:.2f} s")
    ax.set_xticks(x + 0.4 - width / 2, channels)
    ax.set_ylabel("sensor response")
    ax.set_title("electronic-nose readings")
    ax.legend(fontsize=8)
    return [("coffee: the smell readings", svg_of(figure))]
