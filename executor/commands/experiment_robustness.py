"""``anchorplan experiment robustness``: every scenario under the fault knobs, scored on truth.

Runs each scenario over seeds and conditions of the fault knobs (by default the
seeds' settings, each knob's sweep values on their own and three combinations; or
the product of the values given), scores every claim of every run against its
world's evaluator-only truth, and prints per scenario and condition the true
successes, false successes (reported success, truth says no), false claims
(goal atoms reported sensed that the truth denies), honest and dishonest
failures (a stated cause the truth denies) and errors; ``--out`` writes the
markdown report, ``--plot`` the figure. Exit 0 when no run was a false success,
made a false claim, failed dishonestly or raised, 1 otherwise, 2 for bad input
(checked before anything runs).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from executor import arguments
from executor.errors import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    CliError,
    interruption,
)
from executor.experiments.robustness.conditions import PRESETS
from executor.output_files import (
    OutputError,
    check_distinct,
    check_figure,
    check_output,
    write_output,
)
from executor.progress import progress
from executor.scenario import RUN_OPTIONS, WORLD_OPTIONS, RunOption
from executor.scenarios import SCENARIOS

#: Seeds per scenario and condition unless told otherwise.
SEEDS = 50

HELP = (
    "the robustness sweep: every scenario under the fault knobs, every claim "
    "scored against the world's truth (true / false successes, false claims, "
    "honest / dishonest failures, errors); with no options, "
    f"{SEEDS} seeds x {len(PRESETS)} conditions (the seeds' settings, each knob's "
    "sweep values on their own, three combinations) x "
    f"{len(SCENARIOS)} scenarios = {SEEDS * len(PRESETS) * len(SCENARIOS)} runs"
)

#: The most seeds per cell, and runs in one sweep.
MAX_SEEDS = 10_000
MAX_RUNS = 1_000_000

#: The most local worker processes.
MAX_WORKERS = 256


def add_robustness_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment robustness`` (a flag per fault knob)."""
    from worlds.knobs import KNOBS

    parser.add_argument(
        "--scenarios",
        metavar="A,B",
        help=f"comma-separated scenarios (default: all: {','.join(SCENARIOS)})",
    )
    add = arguments.add_number
    add(parser, "--seeds", arguments.count(1, MAX_SEEDS), SEEDS, "seeds per cell")
    add(parser, "--first-seed", arguments.seed, 0, "first seed", metavar="S")
    for knob in KNOBS:
        option = RUN_OPTIONS[knob.name]
        parser.add_argument(
            knob.flag,
            dest=knob.name,
            type=option.type,
            nargs="+",
            metavar=knob.metavar,
            help=f"{option.help}: values to sweep (the product of all given; none "
            "given: the default conditions)",
        )
    for name, (option, takers) in _sweep_options().items():
        parser.add_argument(
            arguments.flag_of(name),
            dest=f"set_{name}",
            type=option.type,
            metavar=option.metavar,
            help=f"{', '.join(takers)}: {option.help} (default {option.sweep})",
        )
    detector = WORLD_OPTIONS["detector"]
    parser.add_argument(
        "--detector",
        choices=detector.choices,
        help="the camera detector of every world: pixels (colour and depth "
        "pixels only) or oracle (default: each world's: pixels in the scenario "
        "worlds)",
    )
    workers = arguments.count(1, MAX_WORKERS)
    parser.add_argument(
        "--workers",
        type=workers,
        default=os.cpu_count() or 1,
        metavar="N",
        help=f"local worker processes, {workers.bounds()} (default: the core count; "
        "1: in-process)",
    )
    parser.add_argument(
        "--ray",
        metavar="ADDRESS",
        help='run on Ray: "local" (start one here), "auto" or a cluster address '
        '(needs pip install -e ".[cluster]")',
    )
    parser.add_argument(
        "--json", action="store_true", help="print the rows and summary"
    )
    parser.add_argument(
        "--out",
        type=arguments.file_name,
        metavar="FILE",
        help="write the markdown report (not written if the sweep is interrupted)",
    )
    parser.add_argument(
        "--plot",
        type=arguments.file_name,
        metavar="FILE.png",
        help="write the stacked-bar figure (.png, .svg or .pdf)",
    )


def _sweep_options() -> dict[str, tuple[RunOption, list[str]]]:
    """Return the scenarios' own options the sweep sets: name -> (option, scenarios).

    Those a scenario declares with a sweep value (the library's books per cart);
    the option is the first declaring scenario's, the list names every scenario
    that declares it.
    """
    found: dict[str, tuple[RunOption, list[str]]] = {}
    for spec in SCENARIOS.values():
        for name, option in spec.options.items():
            if option.sweep is not None:
                found.setdefault(name, (option, []))[1].append(spec.name)
    return found


def _given(args: argparse.Namespace) -> dict[str, Any]:
    """Return the scenario options given on the command line (name -> value)."""
    return {
        name: getattr(args, f"set_{name}")
        for name in _sweep_options()
        if getattr(args, f"set_{name}", None) is not None
    }


def _bad(message: str) -> CliError:
    return CliError(f"experiment robustness: {message}", EXIT_BAD_INPUT)


def scenarios_of(text: str | None) -> list[str]:
    """Return the scenarios asked for, in registry order.

    Raises:
        CliError: For an unknown or empty name.
    """
    if text is None:
        return list(SCENARIOS)
    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise _bad(f"--scenarios {text!r} has an empty name (give A,B)")
    for name in names:
        if name not in SCENARIOS:
            raise _bad(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    return [n for n in SCENARIOS if n in names]


def check_settings(args: argparse.Namespace) -> None:
    """Refuse bad seeds, sizes and outputs before anything runs.

    (Each flag's own bounds are checked as the command line is read.)

    Raises:
        CliError: Exit 2, naming the option.
    """
    last = args.first_seed + args.seeds - 1
    if last > arguments.MAX_SEED:
        raise _bad(
            f"--first-seed {args.first_seed} with --seeds {args.seeds} goes past "
            f"the last seed, {arguments.MAX_SEED}"
        )
    runs = sweep_size(args)
    if runs > MAX_RUNS:
        raise _bad(
            f"{runs} runs (scenarios x conditions x --seeds) is more than "
            f"{MAX_RUNS}; sweep fewer knob values or seeds"
        )
    try:
        check_distinct({"--out": args.out, "--plot": args.plot})
        if args.out is not None:
            check_output(args.out, "--out")
        if args.plot is not None:
            check_figure(args.plot, "--plot")
    except OutputError as error:
        raise _bad(str(error)) from None
    if args.ray is not None:
        from executor.experiments.robustness.sweep import SweepError, import_ray

        try:
            import_ray()
        except SweepError as error:
            raise _bad(str(error)) from None


def sweep_size(args: argparse.Namespace) -> int:
    """Return how many runs the sweep asks for (counted, not listed).

    Raises:
        CliError: For an unknown scenario.
    """
    from executor.experiments.robustness.conditions import KNOBS

    values = [set(getattr(args, k) or ()) for k in KNOBS]
    conditions = len(PRESETS)
    if any(values):
        conditions = 1
        for given in values:
            conditions *= max(1, len(given))
    return len(scenarios_of(args.scenarios)) * conditions * args.seeds


def plan_tasks(args: argparse.Namespace) -> list[Any]:
    """Return the sweep's tasks, every scenario and condition checked first.

    Raises:
        CliError: Exit 2 for a bad knob value, a knob a scenario's world does
            not apply, or a scenario without a truth scorer.
    """
    from executor.experiments.robustness.conditions import KNOBS, product

    names = scenarios_of(args.scenarios)
    try:  # the knob table's checks, before the simulator is imported
        conditions = product({k: getattr(args, k) for k in KNOBS})
    except ValueError as error:
        raise _bad(str(error)) from None
    from executor.errors import SetupError
    from executor.experiments.robustness.sweep import Task, settings_of, tasks_of
    from executor.experiments.robustness.truth import truth_scorer
    from executor.runner import world_params
    from executor.scenarios import scenario

    specs = [scenario(name) for name in names]
    given = _given(args)
    for name in given:
        if not any(name in spec.options for spec in specs):
            flag = arguments.flag_of(name)
            raise _bad(f"{flag}: none of the scenarios swept takes it")
    for spec in specs:
        try:
            truth_scorer(spec)
            settings = settings_of(spec, given, args.detector)
            for condition in conditions:
                world_params(spec, Task(spec, 0, condition, settings).options())
        except SetupError as error:
            raise _bad(f"{spec.name}: {error}") from None
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    return tasks_of(specs, conditions, seeds, given, args.detector)


def command_line(args: argparse.Namespace) -> str:
    """Return the command line that reproduces the sweep (for its report)."""
    from worlds.knobs import KNOBS

    words = ["anchorplan experiment robustness"]
    if args.scenarios:
        words.append(f"--scenarios {args.scenarios}")
    words += [f"--seeds {args.seeds}", f"--first-seed {args.first_seed}"]
    for knob in KNOBS:
        values = getattr(args, knob.name)
        if values:
            words.append(f"{knob.flag} " + " ".join(knob.text(v) for v in values))
    for name, value in _given(args).items():
        words.append(f"{arguments.flag_of(name)} {value}")
    if args.detector:
        words.append(f"--detector {args.detector}")
    words.append(f"--workers {args.workers}")
    for option in ("ray", "out", "plot"):
        if getattr(args, option):
            words.append(f"--{option} {getattr(args, option)}")
    if args.json:
        words.append("--json")
    return " ".join(words)


def git_commit() -> str | None:
    """Return the checkout's commit (``-dirty`` if changed), or None without git."""
    root = Path(__file__).resolve().parents[2]
    try:
        done = subprocess.run(
            ["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() or None if done.returncode == 0 else None


def run_robustness(args: argparse.Namespace) -> int:
    """Run the sweep; print the table (or JSON); write the report and figure.

    Returns:
        0 when no run was a false success, made a false claim, failed
        dishonestly or raised, else 1.

    Raises:
        CliError: For bad input (exit 2), checked before any run.
    """
    check_settings(args)
    tasks = plan_tasks(args)
    from executor.experiments.robustness.summary import summarise, text_table
    from executor.experiments.robustness.sweep import SweepError, run_tasks

    where = f"Ray ({args.ray})" if args.ray else f"{args.workers} worker(s)"
    print(
        f"anchorplan: experiment robustness: {len(tasks)} runs on {where}; Ctrl-C "
        "stops it (no report is written then)",
        file=sys.stderr,
    )
    start = time.perf_counter()
    finished_runs = 0

    def tick(advance: Any) -> None:
        nonlocal finished_runs
        finished_runs += 1
        advance()

    with progress(len(tasks), "robustness runs") as advance:
        try:
            finished = run_tasks(
                tasks,
                workers=args.workers,
                ray=args.ray,
                advance=lambda: tick(advance),
            )
        except SweepError as error:
            raise _bad(str(error)) from None
        except KeyboardInterrupt as error:  # Ctrl-C, SIGTERM, a worker stopped
            detail = f"after {finished_runs} of {len(tasks)} runs; no report written"
            raise interruption(error, detail) from None
    rows = list(finished.rows)
    summary = summarise(rows)
    footer = timing(args, len(rows), time.perf_counter() - start, finished)
    _write_outputs(args, rows, summary, footer)
    if args.json:
        print(json.dumps({"runs": rows, "summary": summary}, indent=1))
    else:
        print(text_table(summary))
        print(footer)
    bad = any(
        e["false_success"]
        or e["false_claims"]
        or e["dishonest_failures"]
        or e["errors"]
        for e in summary
    )
    return EXIT_FAILED if bad else EXIT_OK


def timing(args: argparse.Namespace, runs: int, seconds: float, finished: Any) -> str:
    """Return the footer's one line of wall times (never part of the rows)."""
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    where = f"Ray ({args.ray})" if args.ray else f"{args.workers} worker(s)"
    each = ", ".join(f"{k} {v:.1f}" for k, v in finished.seconds_per_run().items())
    return (
        f"{runs} runs in {seconds:.0f} s on {where}, load average {load}; "
        f"seconds per run in a worker: {each}"
    )


def _write_outputs(
    args: argparse.Namespace,
    rows: list[dict[str, Any]],
    summary: list[dict[str, Any]],
    footer: str,
) -> None:
    """Write ``--out`` and ``--plot`` (a note on stderr for each)."""
    from executor.experiments.robustness.markdown import markdown
    from executor.experiments.robustness.plot import plot

    try:
        if args.out is not None:
            text = markdown(
                rows,
                summary,
                command=command_line(args),
                when=datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                commit=git_commit(),
                timing=footer,
            )
            write_output(args.out, "--out", text.encode("utf-8"))
            print(f"anchorplan: wrote {args.out}", file=sys.stderr)
        if args.plot is not None:
            plot(summary, args.plot)
            print(f"anchorplan: wrote {args.plot}", file=sys.stderr)
    except OutputError as error:
        raise _bad(str(error)) from None
