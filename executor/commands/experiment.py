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

from executor import arguments
from executor.commands import experiment_detector, experiment_robustness
from executor.errors import EXIT_FAILED, EXIT_OK, CliError
from executor.output_files import (
    OutputError,
    check_distinct,
    check_output,
    write_output,
)
from executor.progress import progress
from executor.scenario import WORLD_OPTIONS

HELP = "run a paper's experiment and print its table (variance, report, ...)"

#: World seeds of the report's scenario experiments unless told otherwise.
REPORT_SEEDS = 20

#: The most world seeds a report runs per scenario.
MAX_REPORT_SEEDS = 10_000

#: The camera detectors a report may run every scenario world with.
DETECTORS = WORLD_OPTIONS["detector"].choices

#: The largest first world seed (world seeds are 32-bit).
MAX_FIRST_SEED = 2**32 - 1 - MAX_REPORT_SEEDS


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment report``."""
    seeds = arguments.count(1, MAX_REPORT_SEEDS)
    what = "world seeds per scenario (F..F+N-1, F the --first-seed)"
    arguments.add_number(parser, "--seeds", seeds, REPORT_SEEDS, what)
    arguments.add_number(
        parser,
        "--first-seed",
        arguments.count(0, MAX_FIRST_SEED),
        0,
        "the scenario experiments' first world seed",
    )
    parser.add_argument(
        "--detector",
        choices=DETECTORS,
        help="the camera detector of every scenario world (default: each "
        "world's, pixels)",
    )
    parser.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="run only these experiments (default: all registered: suitcase, "
        "coffee, variance, ...)",
    )
    parser.add_argument(
        "--out",
        type=arguments.file_name,
        metavar="FILE",
        help="write the markdown here (default: stdout)",
    )
    parser.add_argument(
        "--html",
        type=arguments.file_name,
        metavar="FILE",
        help="also write the report as one HTML page",
    )


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse ``--out`` and ``--html`` paths that cannot be written, before anything runs.

    Raises:
        CliError: As :func:`executor.output_files.check_output` refuses them, or
            for both naming one file.
    """
    try:
        check_distinct({"--out": args.out, "--html": args.html})
        if args.out is not None:
            check_output(args.out, "--out")
        if args.html is not None:
            check_output(args.html, "--html")
    except OutputError as error:
        raise CliError(f"experiment report: {error}") from None


def report_command(args: argparse.Namespace) -> str:
    """Return the command line that reproduces a report (for its header)."""
    words = ["anchorplan experiment report", f"--seeds {args.seeds}"]
    if args.first_seed:
        words.append(f"--first-seed {args.first_seed}")
    if args.detector:
        words.append(f"--detector {args.detector}")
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
    _check_outputs(args)
    from executor.experiments import experiments_of
    from executor.scenarios import SCENARIOS

    known = experiments_of(SCENARIOS.values())
    names = args.only or list(known)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise CliError(
            f"experiment report: unknown experiment {unknown[0]!r}; "
            f"known: {', '.join(known)}"
        )
    # The simulator is imported only when experiments run.
    from executor.errors import SetupError
    from executor.experiments import Settings, report, run_experiments
    from executor.runner import PlanCache
    from executor.symbols import SymbolTableError

    first = args.first_seed
    settings = Settings(
        seeds=tuple(range(first, first + args.seeds)), detector=args.detector
    )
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
    try:
        if args.html is not None:
            from executor.report.experiments_html import experiments_html

            page = experiments_html(text, results)
            write_output(args.html, "--html", page.encode("utf-8"))
            print(f"wrote {args.html}", file=sys.stderr)
        if args.out is not None:
            write_output(args.out, "--out", text.encode("utf-8"))
            print(f"wrote {args.out}: {', '.join(n for n, _ in results)}")
    except OutputError as error:
        raise CliError(f"experiment report: {error}") from None
    if args.out is None:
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
    "detector": (
        experiment_detector.HELP,
        experiment_detector.add_detector_arguments,
        experiment_detector.run_detector,
    ),
    "robustness": (
        experiment_robustness.HELP,
        experiment_robustness.add_robustness_arguments,
        experiment_robustness.run_robustness,
    ),
}


#: A sub-command's ``(add_arguments, run)``, loaded when its parser is made.
Loader = Callable[
    [], tuple[Callable[[argparse.ArgumentParser], None], Callable[..., int]]
]


def _ready(
    add: Callable[[argparse.ArgumentParser], None], run: Callable[..., int]
) -> Loader:
    """Return the loader of a sub-command whose functions are at hand."""

    def loader() -> tuple[
        Callable[[argparse.ArgumentParser], None], Callable[..., int]
    ]:
        return add, run

    return loader


def _entry_points(arguments_entry: str, run_entry: str) -> Loader:
    """Return the loader of a scenario's sub-command, named by entry points."""

    def loader() -> tuple[
        Callable[[argparse.ArgumentParser], None], Callable[..., int]
    ]:
        from executor.scenario import load

        return load(arguments_entry), load(run_entry)

    return loader


def subcommands() -> dict[str, tuple[str, Loader]]:
    """Return every sub-command: the report, the sweep, then the scenarios' own.

    A scenario brings its commands in its record (``Scenario.commands``: coffee's
    ``nose``, the library's ``variance``), in registry order; their modules are
    imported only when their parser is made.

    Raises:
        ValueError: If a scenario's command has the name of another.
    """
    from executor.scenarios import SCENARIOS

    commands = {
        name: (help_text, _ready(add, run))
        for name, (help_text, add, run) in SUBCOMMANDS.items()
    }
    for spec in SCENARIOS.values():
        for command in spec.commands:
            if command.name in commands:
                raise ValueError(
                    f"scenario {spec.name!r}: a command {command.name!r} exists already"
                )
            loader = _entry_points(command.arguments, command.run)
            commands[command.name] = (command.help, loader)
    return commands


def add_arguments(parser: argparse.ArgumentParser, only: str | None = None) -> None:
    """Add one sub-parser per experiment.

    Args:
        parser: The ``experiment`` parser.
        only: The experiment about to run: only its options are declared and
            its module imported (the others get a bare entry); None, or another
            word, declares all.
    """
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    commands = subcommands()
    for name, (help_text, loader) in commands.items():
        if only in commands and name != only:
            sub.add_parser(name)
            continue
        add, run_fn = loader()
        exp_parser = sub.add_parser(name, help=help_text, description=help_text)
        add(exp_parser)
        exp_parser.set_defaults(_experiment=run_fn)


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiment."""
    return int(args._experiment(args))
