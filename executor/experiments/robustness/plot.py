"""The sweep's figure: one panel per scenario, outcomes stacked per condition."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from executor.report.figures import write_figure

#: Outcome -> (legend, colour), bottom to top of a bar.
STACK = (
    ("true_success", "true success", "#4c9a2a"),
    ("false_success", "false success", "#d62728"),
    ("honest_failure", "honest failure", "#9e9e9e"),
    ("dishonest_failures", "dishonest failure", "#ff7f0e"),
    ("errors", "error", "#000000"),
)


def plot(
    summary: Sequence[Mapping[str, Any]], path: str, option: str = "--plot"
) -> None:
    """Write the stacked-bar figure of a summary to ``path`` (headless).

    The format is the one the suffix names (``.png``, ``.svg``, ``.pdf``).

    Raises:
        ValueError: If the summary is empty.
        executor.output_files.OutputError: If the file cannot be written
            (naming ``option``).
    """
    if not summary:
        raise ValueError("nothing to plot: the summary is empty")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenarios = list(dict.fromkeys(e["scenario"] for e in summary))
    fig, axes = plt.subplots(
        len(scenarios),
        1,
        figsize=(10, 2.6 * len(scenarios) + 0.8),
        squeeze=False,
        sharex=True,
    )
    for axis, name in zip(axes[:, 0], scenarios, strict=True):
        entries = [e for e in summary if e["scenario"] == name]
        labels = [e["condition"] for e in entries]
        bottom = [0] * len(entries)
        for key, legend, colour in STACK:
            heights = [e[key] for e in entries]
            axis.bar(labels, heights, bottom=bottom, color=colour, label=legend)
            bottom = [b + h for b, h in zip(bottom, heights, strict=True)]
        axis.set_title(name)
        axis.set_ylabel("runs")
    axes[-1, 0].tick_params(axis="x", labelrotation=35)
    for label in axes[-1, 0].get_xticklabels():
        label.set_horizontalalignment("right")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncols=len(STACK), fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    plt.close(fig)
    write_figure(fig, path, option, dpi=100)
