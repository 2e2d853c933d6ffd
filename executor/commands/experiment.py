"""``anchorplan experiment NAME``: reproduce a paper's experiment, print its table.

``anchorplan experiment report`` runs every registered scenario's experiments
(:mod:`executor.experiments`) and writes the markdown of ``docs/experiments.md``;
``experiment robustness`` sweeps the scenarios under sensor faults. The other
sub-commands are the scenarios' own (``Scenario.commands``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

from executor.commands import experiment_robustness
from executor.errors import EXIT_FAILED, EXIT_OK, CliError
from executor.progress import progress

HELP = "run a paper's experiment and print its table (variance, report, ...)"

#: World seeds of the report's scenario experiments unless told otherwise.
REPORT_SEEDS = 20


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment report``."""
    parser.add_argument(
        "--seeds",
        type=int,
        default=REPORT_SEEDS,
        metavar="N",
        help=f"world seeds 0..N-1 per scenario (default {REPORT_SEEDS})",
    )
    parser.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="run only these experiments (default: all registered: suitcase, "
        "coffee, variance, ...)",
    )
    parser.add_argument(
        "--out", metavar="FILE", help="write the markdown here (default: stdout)"
    )
    parser.add_argument(
        "--html", metavar="FILE", help="also write the report as one HTML page"
    )


def _check_out(path: str, option: str = "--out") -> None:
    """Refuse an ``--out`` that cannot be written, before anything runs.

    Raises:
        CliError: If the path is a directory, its directory is missing, or either
            is not writable.
    """
    from executor.report.outputs import OutputError, check_writable

    try:
        check_writable(path, option)
    except OutputError as error:
        raise CliError(f"experiment report: {error}") from None


def report_command(args: argparse.Namespace) -> str:
    """Return the command line that reproduces a report (for its header)."""
    words = ["anchorplan experiment report", f"--seeds {args.seeds}"]
    if args.only:
        words.append("--only " + " ".join(args.only))
    if args.out:
        words.append(f"--out {args.out}")
    if args.html:
        words.append(f"--html {args.html}")
    return " ".join(words)


def run_report(args: argparse.Namespace) -> int:
    """Run the registered experiments and print or write their markdown.

    Returns:
        0 when every experiment meets its claim, 1 when one does not (the
        document is written either way).

    Raises:
        CliError: For an unknown experiment, ``--seeds`` below 1, an unwritable
            ``--out``, or a scenario that cannot be set up (exit 2).
    """
    if args.seeds < 1:
        raise CliError(f"experiment report: --seeds must be >= 1, got {args.seeds}")
    if args.out:
        _check_out(args.out)
    if args.html:
        _check_out(args.html, "--html")
    # The simulator is imported only when experiments run.
    from executor.errors import SetupError
    from executor.experiments import (
        Settings,
        experiments_of,
        report,
        run_experiments,
    )
    from executor.runner import PlanCache
    from executor.scenarios import SCENARIOS
    from executor.symbols import SymbolTableError

    known = experiments_of(SCENARIOS.values())
    names = args.only or list(known)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise CliError(
            f"experiment report: unknown experiment {unknown[0]!r}; "
            f"known: {', '.join(known)}"
        )
    settings = Settings(seeds=tuple(range(args.seeds)))
    start = time.perf_counter()
    plans = PlanCache()
    results = []
    ordered = [n for n in known if n in names]
    try:
        with progress(len(ordered), "experiments") as advance:
            for name in ordered:
                advance(0, name)
                results += run_experiments([name], known, settings, plans)
                advance()
    except (SetupError, SymbolTableError) as error:  # e.g. a bad smell model
        raise CliError(f"experiment report: {error}") from None
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    text = report(
        results,
        settings,
        command=report_command(args),
        when=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        load=load,
        seconds=time.perf_counter() - start,
    )
    if args.html:
        from executor.report.experiments_html import experiments_html

        try:
            Path(args.html).write_text(
                experiments_html(text, results), encoding="utf-8"
            )
        except OSError as error:
            raise CliError(
                f"experiment report: cannot write {args.html}: {error}"
            ) from None
        print(f"wrote {args.html}", file=sys.stderr)
    if args.out:
        try:
            Path(args.out).write_text(text, encoding="utf-8")
        except OSError as error:
            raise CliError(
                f"experiment report: cannot write {args.out}: {error}"
            ) from None
        print(f"wrote {args.out}: {', '.join(n for n, _ in results)}")
    else:
        print(text, end="")
    return EXIT_OK if all(r.met for _, r in results) else EXIT_FAILED


#: The sub-commands that go over the scenarios: name -> (help, add_arguments, run).
SUBCOMMANDS: dict[
    str,
    tuple[str, Callable[[argparse.ArgumentParser], None], Callable[..., int]],
] = {
    "report": (
        "run the registered experiments (suitcase, coffee, variance, ...) and "
        "write their markdown (docs/experiments.md)",
        add_report_arguments,
        run_report,
    ),
    "robustness": (
        experiment_robustness.HELP,
        experiment_robustness.add_robustness_arguments,
        experiment_robustness.run_robustness,
    ),
}


def subcommands() -> dict[
    str, tuple[str, Callable[[argparse.ArgumentParser], None], Callable[..., int]]
]:
    """Return every sub-command: the report, the sweep, then the scenarios' own.

    A scenario brings its commands in its record (``Scenario.commands``: coffee's
    ``nose``, the library's ``variance``), in registry order.

    Raises:
        ValueError: If a scenario's command has the name of another.
    """
    from executor.scenario import load
    from executor.scenarios import SCENARIOS

    commands = dict(SUBCOMMANDS)
    for spec in SCENARIOS.values():
        for command in spec.commands:
            if command.name in commands:
                raise ValueError(
                    f"scenario {spec.name!r}: a command {command.name!r} exists already"
                )
            commands[command.name] = (
                command.help,
                load(command.arguments),
                load(command.run),
            )
    return commands


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add one sub-parser per experiment."""
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    for name, (help_text, add, run_fn) in subcommands().items():
        exp_parser = sub.add_parser(name, help=help_text, description=help_text)
        add(exp_parser)
        exp_parser.set_defaults(_experiment=run_fn)


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiment."""
    return int(args._experiment(args))
