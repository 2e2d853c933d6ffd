"""A progress bar for long commands: on stderr, and only when stderr is a terminal.

Nothing is ever written to stdout, so ``--json`` output and redirected
reports stay as they were; in a pipe or a log file the bar is silent.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import IO, Any, Protocol


class Advance(Protocol):
    """What a command calls once per unit of work done."""

    def __call__(self, steps: int = 1, note: str = "") -> None:
        """Count ``steps`` units done; ``note`` says what is being done now."""


@contextmanager
def progress(
    total: int, description: str, stream: IO[str] | None = None
) -> Iterator[Advance]:
    """Show a bar of ``total`` units on ``stream`` (stderr) if it is a terminal.

    Args:
        total: Units of work (runs, books, problems).
        description: What is being done.
        stream: Where to draw; None is ``sys.stderr``.

    Yields:
        The function to call as units are done (a no-op off a terminal).

    >>> import io
    >>> with progress(3, "runs", io.StringIO()) as advance:
    ...     advance(); advance(2, "last")
    """
    out = sys.stderr if stream is None else stream
    if not _is_terminal(out):
        yield _silent
        return
    bar = _bar(out)
    with bar:
        task = bar.add_task(description, total=total, note="")

        def advance(steps: int = 1, note: str = "") -> None:
            bar.update(task, advance=steps, note=note)

        yield advance


class StepProgress:
    """A run's progress line: shown once the run has taken ``delay`` seconds.

    Before the plan is known it says the run is setting up (reading, planning,
    building the world); once :meth:`start` gives the plan's length it counts
    plan steps, with the step under way. A run shorter than ``delay`` shows
    nothing; so does one whose stream is not a terminal.

    Args:
        description: What is being done (``traffic``).
        delay: Seconds before the line appears.
        stream: Where to draw; None is ``sys.stderr``.
    """

    def __init__(
        self, description: str, delay: float = 2.0, stream: IO[str] | None = None
    ) -> None:
        self.description = description
        self._stream = sys.stderr if stream is None else stream
        self._lock = threading.Lock()
        self._bar: Any = None
        self._task: Any = None
        self._total: int | None = None
        self._done = 0
        self._note = "setting up"
        self._closed = False
        self._timer: threading.Timer | None = None
        if _is_terminal(self._stream):
            self._timer = threading.Timer(delay, self._show)
            self._timer.daemon = True
            self._timer.start()

    def _show(self) -> None:
        with self._lock:
            if self._closed or self._bar is not None:
                return
            self._bar = _bar(self._stream)
            self._bar.start()
            self._task = self._bar.add_task(
                self.description,
                total=self._total,
                completed=self._done,
                note=self._note,
            )

    def start(self, total: int) -> None:
        """Count ``total`` plan steps from now on (the plan's longest branch)."""
        with self._lock:
            self._total = total
            self._note = ""
            if self._bar is not None:
                self._bar.update(self._task, total=total, note="")

    def record(self, record: dict[str, Any]) -> None:
        """Advance on each plan step of the trace (a ``Trace`` listener)."""
        if record.get("kind") != "step":
            return
        with self._lock:
            self._done += 1
            self._note = str(record.get("action"))
            if self._bar is not None:
                self._bar.update(self._task, advance=1, note=self._note)

    def close(self) -> None:
        """Remove the line (and never show it)."""
        with self._lock:
            self._closed = True
            if self._timer is not None:
                self._timer.cancel()
            if self._bar is not None:
                self._bar.stop()
                self._bar = None


def _bar(out: IO[str]) -> Any:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[note]}"),
        console=Console(file=out),
        transient=True,
        # Leave stdout alone: it may be a file while stderr is the terminal.
        redirect_stdout=False,
        redirect_stderr=False,
    )


def _is_terminal(stream: IO[str]) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def _silent(steps: int = 1, note: str = "") -> None:
    """Count nothing (no terminal to draw on)."""
