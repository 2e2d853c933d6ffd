"""The report and recording a run was asked for: checked before, written after.

:class:`Outputs` holds the requested paths and the run's image store; the
command checks the paths before the run starts (an unwritable one is bad
input), hands :attr:`Outputs.frames` to the world as its frame sink, and calls
:meth:`Outputs.write` once the run is over, failed or interrupted. Each file
is written through a temporary file and renamed, so an interruption leaves no
half-written file.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from executor.report.figures import FigureFunction
from executor.report.frames import FrameStore
from executor.scenario import Scenario, load

STATUSES = ("ok", "failed", "interrupted")


class OutputError(ValueError):
    """A requested output path that cannot be written."""


def check_writable(path: str | Path, option: str) -> None:
    """Refuse a path that cannot be written, before anything runs.

    Raises:
        OutputError: If the path is a directory, its directory is missing, or
            either is not writable (the message names the option and path).
    """
    target = Path(path)
    parent = target.resolve().parent
    if target.is_dir():
        raise OutputError(f"{option} {str(path)!r} is a directory")
    if not parent.is_dir():
        raise OutputError(f"no directory for {option} {str(path)!r}")
    writable = (
        os.access(target, os.W_OK) if target.exists() else os.access(parent, os.W_OK)
    )
    if not writable:
        raise OutputError(f"cannot write {option} {str(path)!r}")


def replace_atomically(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder."""
    target = Path(path)
    handle, temporary = tempfile.mkstemp(
        prefix=f".{target.name}.", dir=target.resolve().parent
    )
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, _file_mode(target))  # mkstemp made it private (0600)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


def scenario_figures(spec: Scenario) -> FigureFunction | None:
    """Return the figures the scenario of record ``spec`` draws in its report, or None."""
    if spec.figures is None:
        return None
    figures: FigureFunction = load(spec.figures)
    return figures


def _file_mode(target: Path) -> int:
    """Return the mode a new file gets here (or the one ``target`` has)."""
    if target.exists():
        return target.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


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
            check_writable(self.report, "--report")
        if self.mcap:
            check_writable(self.mcap, "--mcap")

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
            OSError: If a file cannot be written after all.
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
            replace_atomically(self.report, page.encode("utf-8"))
            written.append(self.report)
        if self.mcap:
            from executor.report.recording import mcap_bytes

            replace_atomically(self.mcap, mcap_bytes(list(records), frames, summary))
            written.append(self.mcap)
        return written
