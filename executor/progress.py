"""A progress bar for long commands: on stderr, and only when stderr is a terminal.

Nothing is ever written to stdout, so ``--json`` output and redirected
reports stay as they were; in a pipe or a log file the bar is silent.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import IO, Protocol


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
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    bar = Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[note]}"),
        console=Console(file=out),
        transient=True,
    )
    with bar:
        task = bar.add_task(description, total=total, note="")

        def advance(steps: int = 1, note: str = "") -> None:
            bar.update(task, advance=steps, note=note)

        yield advance


def _is_terminal(stream: IO[str]) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def _silent(steps: int = 1, note: str = "") -> None:
    """Count nothing (no terminal to draw on)."""
