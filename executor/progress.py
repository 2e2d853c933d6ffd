"""A progress bar for long commands: on stderr, and only when stderr is a terminal.

Nothing is ever written to stdout, so ``--json`` output and redirected
reports stay as they were; in a pipe or a log file the bar is silent.
"""

from __future__ import annotations

import sys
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
    """A bar over a run's plan steps, started once the plan (its length) is known.

    Args:
        description: What is being done.
        minimum: Show no bar for a plan shorter than this many steps.
        stream: Where to draw; None is ``sys.stderr``.
    """

    def __init__(
        self, description: str, minimum: int = 1, stream: IO[str] | None = None
    ) -> None:
        self.description = description
        self.minimum = minimum
        self._stream = sys.stderr if stream is None else stream
        self._bar: Any = None
        self._task: Any = None

    def start(self, total: int) -> None:
        """Start the bar for ``total`` steps (if long enough and on a terminal)."""
        if self._bar is not None or total < self.minimum:
            return
        if not _is_terminal(self._stream):
            return
        self._bar = _bar(self._stream)
        self._bar.start()
        self._task = self._bar.add_task(self.description, total=total, note="")

    def record(self, record: dict[str, Any]) -> None:
        """Advance on each plan step of the trace (a ``Trace`` listener)."""
        if self._bar is not None and record.get("kind") == "step":
            self._bar.update(self._task, advance=1, note=str(record.get("action")))

    def close(self) -> None:
        """Remove the bar."""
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
