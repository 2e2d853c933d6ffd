"""Errors the CLI turns into one line on stderr and a distinct exit code."""

from __future__ import annotations

#: Exit codes of the CLI.
EXIT_OK = 0
EXIT_FAILED = 1  # the job ran but did not succeed (invalid plan, goal not reached)
EXIT_BAD_INPUT = 2  # malformed input, unknown names, invalid parameters
EXIT_UNSOLVABLE = 3  # no conditional plan exists
EXIT_TIMEOUT = 4  # a time limit was reached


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
