"""The ``anchorplan`` command line: one sub-command per job, errors as one line + exit code."""

from __future__ import annotations

import argparse
import inspect
import os
import signal
import sys
import warnings
from collections.abc import Sequence
from typing import Any, TextIO

from executor import commands
from executor.arguments import Parser
from executor.errors import (
    EXIT_BAD_INPUT,
    EXIT_CODES,
    EXIT_INTERRUPTED,
    EXIT_PIPE,
    EXIT_TERMINATED,
    CliError,
    Interrupted,
    one_line,
)


def build_parser(
    only: str | None = None, target: str | None = None
) -> argparse.ArgumentParser:
    """Build the argument parser with every registered sub-command.

    Args:
        only: the sub-command about to run: only its module is imported (the others get
            a bare entry), so ``anchorplan plan`` does not pay for the imports of
            ``experiment`` or ``bench``.
        target: the word after it (``bench planner``, ``experiment nose``): a
            sub-command whose ``add_arguments`` takes ``only`` then declares that
            target's options alone (a bad flag is refused before the others'
            modules are imported).
    """
    parser = Parser(
        prog="anchorplan",
        description="Plan-based robots with perceptual anchoring.",
        epilog=EXIT_CODES,
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in commands.COMMANDS:
        if only is not None and name != only:
            sub.add_parser(name)
            continue
        module = commands.load(name)
        command_parser = sub.add_parser(
            name, help=module.HELP, description=module.HELP, epilog=EXIT_CODES
        )
        if (
            target is not None
            and "only" in inspect.signature(module.add_arguments).parameters
        ):
            module.add_arguments(command_parser, only=target)
        else:
            module.add_arguments(command_parser)
        command_parser.set_defaults(_module=module)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit code (2 for bad input, never a traceback).

    Args:
        argv: The arguments; None: this process's command line. Then, once the
            command has been interrupted and has cleaned up (a second Ctrl-C
            cuts the cleanup short), the process ignores further Ctrl-C and
            SIGTERM while it exits, so a late one is no traceback.
    """
    standalone = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    words = [a for a in argv if not a.startswith("-")]
    named = words[0] if words and words[0] in commands.COMMANDS else None
    target = words[1] if named is not None and len(words) > 1 else None
    try:
        args = build_parser(named, target).parse_args(argv)
    except SystemExit as done:  # --help (0), or a usage error already printed (2)
        return done.code if isinstance(done.code, int) else EXIT_BAD_INPUT
    except KeyboardInterrupt:  # while the command's modules load
        print("anchorplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    # A warning (a problem naming another domain, say) is one line, like an error.
    warnings.formatwarning = lambda message, *_, **__: (
        f"anchorplan: warning: {one_line(str(message))}\n"
    )
    # SIGTERM unwinds like Ctrl-C: running planner calls are killed with their
    # children, sweep workers are stopped, a run writes the report it was asked for.
    outer = signal.signal(signal.SIGTERM, _terminated)
    stdout = sys.stdout
    sys.stdout = _Output(stdout)  # type: ignore[assignment]
    try:
        code = int(args._module.run(args))
        sys.stdout.flush()  # a full disk or a closed pipe is told here, not at exit
        return code
    except _OutputFailed as failed:
        _silence_stdout(stdout)
        if isinstance(failed.error, BrokenPipeError):  # its reader went away (| head)
            return EXIT_PIPE
        reason = failed.error.strerror or str(failed.error)
        print(
            f"anchorplan: error: cannot write the output: {one_line(reason)}",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except CliError as error:
        print(f"anchorplan: error: {one_line(str(error))}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt as error:
        if standalone:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            outer = signal.SIG_IGN
        print(f"anchorplan: {one_line(str(error)) or 'interrupted'}", file=sys.stderr)
        return int(getattr(error, "exit_code", EXIT_INTERRUPTED))
    finally:
        sys.stdout = stdout
        signal.signal(signal.SIGTERM, outer)  # main() may be called in-process


class _OutputFailed(Exception):
    """Writing to stdout failed (``error``): a closed pipe, a full disk."""

    def __init__(self, error: OSError) -> None:
        super().__init__(str(error))
        self.error = error


class _Output:
    """stdout, whose write errors are told apart from every other ``OSError``."""

    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as error:
            raise _OutputFailed(error) from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as error:
            raise _OutputFailed(error) from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _silence_stdout(stream: TextIO) -> None:
    """Point stdout at ``os.devnull``: what is left unwritten is dropped, not retried at exit."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, stream.fileno())
        os.close(null)
    except (OSError, ValueError, AttributeError):  # no descriptor (in-process callers)
        pass


def _terminated(signum: int, frame: object) -> None:
    """SIGTERM's handler: unwind as at Ctrl-C, exit 143."""
    raise Interrupted("terminated", EXIT_TERMINATED)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
