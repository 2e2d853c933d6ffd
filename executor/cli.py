"""The ``anchorplan`` command line: one sub-command per job, errors as one line + exit code."""

from __future__ import annotations

import argparse
import signal
import sys
import warnings
from collections.abc import Sequence

from executor import commands
from executor.errors import CliError


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """Build the argument parser with every registered sub-command.

    Args:
        only: the sub-command about to run: only its module is imported (the others get
            a bare entry), so ``anchorplan plan`` does not pay for the imports of
            ``experiment`` or ``bench``.
    """
    parser = argparse.ArgumentParser(
        prog="anchorplan",
        description="Plan-based robots with perceptual anchoring.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in commands.COMMANDS:
        if only is not None and name != only:
            sub.add_parser(name)
            continue
        module = commands.load(name)
        command_parser = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(command_parser)
        command_parser.set_defaults(_module=module)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return its exit code (2 for bad input, never a traceback)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    named = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(named if named in commands.COMMANDS else None)
    args = parser.parse_args(argv)
    # A warning (a problem naming another domain, say) is one line, like an error.
    warnings.formatwarning = lambda message, *_, **__: (
        f"anchorplan: warning: {message}\n"
    )
    # SIGTERM unwinds like Ctrl-C, so running planner calls are killed with their children.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        return int(args._module.run(args))
    except CliError as error:
        print(f"anchorplan: error: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("anchorplan: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
