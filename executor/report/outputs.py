"""The report and recording a run was asked for: checked before, written after.

:class:`Outputs` holds the requested paths and the run's image store; the
command checks the paths before the run starts (an unwritable one is bad
input), hands :attr:`Outputs.frames` to the world as its frame sink, and calls
:meth:`Outputs.write` once the run is over, failed or interrupted. Paths are
checked and files written by :mod:`executor.output_files`: never over a device,
a directory or a symbolic link, and through a temporary file renamed, so an
interruption leaves no half-written file.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from executor.output_files import OutputError, check_output, write_output
from executor.report.figures import FigureFunction
from executor.report.frames import FrameStore
from executor.scenario import Scenario, load

__all__ = ["STATUSES", "OutputError", "Outputs", "scenario_figures"]

STATUSES = ("ok", "failed", "interrupted")


def scenario_figures(spec: Scenario) -> FigureFunction | None:
    """Return the figures the scenario of record ``spec`` draws in its report, or None."""
    if spec.figures is None:
        return None
    figures: FigureFunction = load(spec.figures)
    return figures


@dataclass
class Outputs:
    """The outputs one run was asked for (mutable: it collects the images).

    Attributes:
        report: The HTML report's path, or None.
        mcap: The MCAP recording's path, or None.
        frames: The images of the run (the world's frame sink).
    """

    report: str | None = None
    mcap: str | None = None
    frames: FrameStore = field(default_factory=FrameStore)

    @property
    def wanted(self) -> bool:
        """Return True if any output was asked for (then images are kept)."""
        return bool(self.report or self.mcap)

    def check(self) -> None:
        """Refuse unwritable paths before the run.

        Raises:
            OutputError: If a path cannot be written.
        """
        if self.report:
            check_output(self.report, "--report")
        if self.mcap:
            check_output(self.mcap, "--mcap")

    def write(
        self,
        records: Sequence[Mapping[str, Any]],
        summary: Mapping[str, Any],
        *,
        scenario: str,
        status: str,
        figures: FigureFunction | None = None,
    ) -> list[str]:
        """Write every requested output; return the paths written.

        Args:
            records: The trace records so far.
            summary: The run's summary (or what is known of it).
            scenario: The scenario's name.
            status: ``ok``, ``failed`` or ``interrupted``.
            figures: The scenario's figures (:func:`scenario_figures`), or None.

        Raises:
            ValueError: For an unknown status.
            OutputError: If a file cannot be written after all (naming its flag).
        """
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {status!r}")
        written = []
        frames = list(self.frames.frames)
        if self.report:
            from executor.report.html import build_html

            page = build_html(
                list(records),
                frames,
                summary,
                scenario=scenario,
                status=status,
                figures=figures,
            )
            write_output(self.report, "--report", page.encode("utf-8"))
            written.append(self.report)
        if self.mcap:
            from executor.report.recording import mcap_bytes

            data = mcap_bytes(list(records), frames, summary)
            write_output(self.mcap, "--mcap", data)
            written.append(self.mcap)
        return written
