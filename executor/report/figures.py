"""Scenario figures in the report: the contract, and matplotlib drawings as inline SVG.

A scenario names its figures in its record (``Scenario.figures``, an entry point
of a :data:`FigureFunction`); each takes the trace records and the run's images
and returns ``(caption, svg)`` pairs, drawn from what the run recorded or
perceived (anchors, relations, percepts in the believed frame, readings).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    import worlds

Records = Sequence[Mapping[str, Any]]
Figures = list[tuple[str, str]]
#: What a scenario's ``figures`` entry point names.
FigureFunction = Callable[[Records, Iterable["worlds.CapturedFrame"]], Figures]


def svg_of(figure: Figure) -> str:
    """Return a matplotlib figure as an SVG string (its XML header removed)."""
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", bbox_inches="tight")
    text = buffer.getvalue()
    return text[text.index("<svg") :]


def write_figure(figure: Figure, path: str, option: str, dpi: int = 100) -> None:
    """Write a matplotlib figure to ``path`` in the format its suffix names.

    The image is drawn in memory and written by
    :func:`executor.output_files.write_output` (a temporary file renamed over
    ``path``).

    Raises:
        executor.output_files.OutputError: For a suffix that names no image
            format, or a path that cannot be written (naming ``option``).
    """
    from executor.output_files import OutputError, figure_format, write_output

    try:
        kind = figure_format(path)
    except OutputError as error:
        raise OutputError(f"{option}: {error}") from None
    buffer = io.BytesIO()
    figure.savefig(buffer, format=kind, dpi=dpi)
    write_output(path, option, buffer.getvalue())


def last_positions(records: Records) -> dict[str, tuple[float, float]]:
    """Return each symbol's last anchored (x, y), believed frame.

    >>> last_positions([{"kind": "anchoring", "symbol": "b", "position": [1, 2, 0]}])
    {'b': (1.0, 2.0)}
    """
    out: dict[str, tuple[float, float]] = {}
    for r in records:
        if r.get("kind") == "anchoring" and r.get("position") is not None:
            out[str(r["symbol"])] = (float(r["position"][0]), float(r["position"][1]))
    return out


def points_of(records: Records, operation: str) -> list[list[float]]:
    """Return the (x, y) of every anchoring record of one operation."""
    return [
        [float(v) for v in r["position"][:2]]
        for r in records
        if r.get("kind") == "anchoring"
        and r.get("operation") == operation
        and r.get("position") is not None
    ]
