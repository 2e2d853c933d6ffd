"""Errors the CLI turns into one line on stderr and a distinct exit code."""

from __future__ import annotations

import unicodedata

#: Exit codes of the CLI.
EXIT_OK = 0
EXIT_FAILED = 1  # the job ran but did not succeed (invalid plan, goal not reached)
EXIT_BAD_INPUT = 2  # malformed input, unknown names, invalid parameters
EXIT_UNSOLVABLE = 3  # no conditional plan exists
EXIT_TIMEOUT = 4  # a time limit was reached
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT)
EXIT_TERMINATED = 143  # SIGTERM
EXIT_PIPE = 141  # stdout's reader went away (``| head``), as a SIGPIPE would end it

#: The exit codes in words, for the end of every ``--help``.
EXIT_CODES = (
    "exit codes: 0 success, 1 failed run or invalid plan, 2 bad input (one line on "
    "stderr names the flag or file), 3 no conditional plan exists, 4 timeout, "
    "130 interrupted (Ctrl-C), 141 output pipe closed (| head), 143 terminated "
    "(SIGTERM)"
)


def one_line(text: str) -> str:
    r"""Return ``text`` with each control character written as its escape.

    A message quotes what the user gave (a path with a newline in its name, a
    terminal escape, a name that is not UTF-8): printed through this, it stays
    one line and prints as it was given.

    >>> print(one_line("new\nline.pddl: not found"))
    new\nline.pddl: not found
    >>> print(one_line("caf\udce9 \x1b[31m"))
    caf\udce9 \x1b[31m
    """
    return "".join(
        repr(c)[1:-1]
        if unicodedata.category(c) in ("Cc", "Cs") or c in "\u2028\u2029\x85"
        else c
        for c in text
    )


class CliError(Exception):
    """An error reported as one line with an exit code."""

    def __init__(self, message: str, exit_code: int = EXIT_BAD_INPUT) -> None:
        super().__init__(message)
        self.exit_code = exit_code


class SetupError(ValueError):
    """The plan cannot be executed at all (checked before the first step).

    Bad PDDL, no plan, an action without a skill, a skill of the wrong arity, an
    object without a description, a bad run option: the CLI exits 2.
    """


class Interrupted(KeyboardInterrupt):
    """The command was stopped by a signal; it unwinds as at Ctrl-C.

    A ``KeyboardInterrupt``, so whatever writes what it knows on Ctrl-C (a
    run's ``--report``) does so for SIGTERM too. The CLI prints
    ``anchorplan: MESSAGE`` and exits with :attr:`exit_code`.

    Args:
        message: What happened (``terminated``), and what was kept.
        exit_code: 130 for Ctrl-C, 143 for SIGTERM.
    """

    def __init__(self, message: str = "interrupted", exit_code: int = 130) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def interruption(error: KeyboardInterrupt, detail: str) -> Interrupted:
    """Return ``error`` (Ctrl-C or a signal) with ``detail`` added to its message.

    >>> str(interruption(KeyboardInterrupt(), "after 3 of 8 runs"))
    'interrupted after 3 of 8 runs'
    >>> interruption(Interrupted("terminated", 143), "").exit_code
    143
    """
    what = str(error) or "interrupted"
    code = getattr(error, "exit_code", EXIT_INTERRUPTED)
    return Interrupted(f"{what} {detail}".strip(), code)
