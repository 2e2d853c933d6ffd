"""``anchorplan run SCENARIO``: plan a scenario and carry the plan out in its world."""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from executor import arguments
from executor.context import MODES
from executor.core.outcome import STATUSES, GoalAtom
from executor.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, CliError
from executor.output_files import (
    OutputError,
    StreamOutput,
    check_distinct,
    open_stream,
)
from executor.progress import StepProgress
from executor.report.outputs import Outputs, scenario_figures
from executor.scenario import (
    FAULT_OPTIONS,
    RUN_OPTIONS,
    WORLD_OPTIONS,
    RunOption,
    Scenario,
    SummaryLines,
    load,
)
from executor.scenarios import SCENARIOS
from executor.trace import Trace

if TYPE_CHECKING:
    import planner
    from executor.runner import RunReport

HELP = "run a scenario: plan, anchor every symbol, execute (suitcase, coffee, ...)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the scenario, seed, mode and output options."""
    parser.add_argument("scenario", metavar="SCENARIO", help=", ".join(SCENARIOS))
    arguments.add_seed(parser, "world seed")
    parser.add_argument(
        "--mode",
        choices=MODES,
        default="absolute",
        help="how symbols stay anchored (default absolute): none, a fresh image "
        "and Find for every use of a symbol; absolute, anchors kept and "
        "reacquired after the robot moves; relative, as absolute, and re-anchored "
        "through the relations between objects; accuracy, as relative, but "
        "acquired only when a skill needs an anchor more accurate than it is",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--trace",
        type=arguments.file_name,
        metavar="FILE",
        help="write the trace (JSON lines) as the run goes on",
    )
    parser.add_argument("--gui", action="store_true", help="open the pybullet GUI")
    parser.add_argument(
        "--report",
        type=arguments.file_name,
        metavar="FILE.html",
        help="write a self-contained HTML report",
    )
    parser.add_argument(
        "--mcap",
        type=arguments.file_name,
        metavar="FILE.mcap",
        help="write an MCAP recording (Foxglove)",
    )
    for name, option in run_options().items():
        takers = [s for s, spec in SCENARIOS.items() if spec.takes(name)]
        if len(takers) == len(SCENARIOS):
            takers = ["every scenario"]
        flag, text = (
            f"--{name.replace('_', '-')}",
            f"{', '.join(takers)}: {option.help}",
        )
        if option.flag:
            parser.add_argument(
                flag, dest=name, action="store_const", const=True, help=text
            )
        else:
            parser.add_argument(
                flag,
                dest=name,
                type=option.type,
                metavar=option.metavar,
                choices=option.choices,
                help=text,
            )


def run_options() -> dict[str, RunOption]:
    """Return every run option a scenario takes: each scenario's own, the knobs, the detector.

    Raises:
        ValueError: If two scenarios declare options of one name that differ.
    """
    options: dict[str, RunOption] = {}
    for spec in SCENARIOS.values():
        for name, option in spec.options.items():
            if options.setdefault(name, option) != option:
                raise ValueError(
                    f"scenario {spec.name!r} declares --{name.replace('_', '-')} "
                    "unlike another scenario"
                )
    return {**options, **RUN_OPTIONS, **WORLD_OPTIONS}


def account(
    report: RunReport, trace: Trace, summary: SummaryLines | None = None
) -> str:
    """Return a readable account of a run: the plan, each step, the outcome.

    ``summary`` is what the scenario adds (``Scenario.summary``): the lines of
    its own trace records, and lines after the outcome.
    """
    summary = summary or SummaryLines()
    lines = [f"scenario {report.scenario} (seed {report.seed}, mode {report.mode})"]
    for record in trace.records:
        kind = record["kind"]
        if kind == "plan":
            lines.append(f"plan ({record['purpose']}): {record['plan']}")
        elif kind == "step":
            used = ", ".join(
                f"{s} at ({', '.join(f'{v:.2f}' for v in p[:2])})"
                for s, p in record["anchors"].items()
                if p is not None
            )
            lines.append(f"  t={record['time']:6.2f}  {record['action']:<32} {used}")
        elif kind == "branch":
            observed = ", ".join(
                f"{a} = {str(v).lower()}" for a, v in record["observed"].items()
            )
            lines.append(f"           branch: {observed}")
        elif kind == "ambiguity":
            lines.append(
                f"           {record['symbol']} is ambiguous: "
                f"{record['candidates']} candidates, observe "
                f"{', '.join(record['distinguishing'])}"
            )
        elif kind == "anchoring" and record["operation"] == "disambiguated":
            lines.append(f"           {record['symbol']} is {record['candidate']}")
        elif kind == "acquisition" and record.get("failed"):
            lines.append(f"           {record['category']}: acquisition failed, again")
        elif (line := summary.record(record)) is not None:
            lines.append(line)
    counts = ", ".join(f"{k} {v}" for k, v in report.anchoring.items())
    outcome = "success" if report.success else f"FAILED: {report.reason}"
    lines.append(
        f"{outcome}: {report.steps} steps, {report.replans} replans; anchoring: "
        f"{counts}; hand camera {report.hand_camera}"
    )
    lines += summary.outcome(report)
    failed = (
        f" ({report.failed_acquisitions} failed and repeated)"
        if report.failed_acquisitions
        else ""
    )
    verification = report.verification
    if verification.get("acquisitions") or verification.get("sensing"):
        lines.append(
            f"verification (apart from the above): {verification.get('steps', 0)} "
            f"steps, {verification.get('acquisitions', 0)} head-camera acquisitions, "
            f"{verification.get('sensing', 0)} sensed"
            + (
                f" ({verification['looks']} of the acquisitions looked again at "
                "candidates)"
                if verification.get("looks")
                else ""
            )
        )
    if report.goal:
        lines.append(f"goal: {goal_summary(report.goal)}")
    lines.append(f"MV operations (head camera): {report.mv_operations}{failed}")
    return "\n".join(lines)


def _write_outputs(
    outputs: Outputs,
    spec: Scenario,
    trace: Trace,
    args: argparse.Namespace,
    status: str,
    reason: str,
    summary: dict[str, Any] | None = None,
) -> None:
    """Write the report and recording asked for (a note on stderr for each)."""
    if not outputs.wanted:
        return
    if summary is None:
        summary = {"scenario": args.scenario, "seed": args.seed, "mode": args.mode}
        summary["reason"] = reason
    try:
        written = outputs.write(
            trace.records,
            summary,
            scenario=spec.name,
            status=status,
            figures=scenario_figures(spec),
        )
    except OutputError as error:
        raise CliError(str(error)) from None
    for path in written:
        print(f"anchorplan: wrote {path} ({status})", file=sys.stderr)


def _check_knobs(args: argparse.Namespace) -> None:
    """Refuse fault knobs that do not go together (one needing another off), at once.

    Raises:
        CliError: Naming the knobs (exit 2).
    """
    from worlds import knobs

    given = {
        name: getattr(args, name)
        for name in FAULT_OPTIONS
        if getattr(args, name) is not None
    }
    try:
        knobs.check(given)
    except ValueError as error:
        raise CliError(str(error)) from None


def _close_trace(sink: StreamOutput | None) -> None:
    """Close ``--trace``; a write that failed during the run is bad output (exit 2).

    Raises:
        CliError: If the trace could not be written (a full disk, say).
    """
    if sink is None:
        return
    try:
        sink.close()
    except OutputError as error:
        raise CliError(str(error)) from None


def plan_length(plan: planner.Node | None) -> int:
    """Return the steps on the plan's longest branch (0 without a plan)."""
    import planner

    return planner.plan_stats(plan).depth


def run(args: argparse.Namespace) -> int:
    """Run the scenario; exit 0 on success, 1 if the goal was not reached."""
    spec = SCENARIOS.get(args.scenario)
    if spec is None:
        raise CliError(
            f"unknown scenario {args.scenario!r}; known: {', '.join(SCENARIOS)}",
            EXIT_BAD_INPUT,
        )
    refused = spec.untaken({name: getattr(args, name) for name in run_options()})
    if refused is not None:
        raise CliError(refused)
    _check_knobs(args)
    outputs = Outputs(report=args.report, mcap=args.mcap)
    try:
        outputs.check()
        given = {"--report": args.report, "--mcap": args.mcap, "--trace": args.trace}
        check_distinct(given)
        sink = open_stream(args.trace, "--trace") if args.trace else None
    except OutputError as error:
        raise CliError(str(error), EXIT_BAD_INPUT) from None
    try:
        report, trace = _run(args, spec, outputs, sink)
    except BaseException:
        if sink is not None:
            sink.close(check=False)  # the run's own error is the one to report
        raise
    _write_outputs(
        outputs,
        spec,
        trace,
        args,
        "ok" if report.success else "failed",
        report.reason,
        report.to_json(),
    )
    if args.json:
        print(json.dumps(report.to_json()))
    else:
        print(
            account(report, trace, None if spec.summary is None else load(spec.summary))
        )
    _close_trace(sink)
    if not report.success:
        if args.json:
            print(f"anchorplan: run failed: {report.reason}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _run(
    args: argparse.Namespace,
    spec: Scenario,
    outputs: Outputs,
    sink: StreamOutput | None,
) -> tuple[RunReport, Trace]:
    """Run the scenario; write the outputs of a run that fails to start or is cut.

    Raises:
        CliError: If the scenario cannot be set up (exit 2).
    """
    # The simulator is imported only by the commands that simulate.
    from executor.errors import SetupError
    from executor.runner import run_scenario
    from executor.symbols import SymbolTableError

    steps = StepProgress(f"{args.scenario}: plan steps")
    trace = Trace(sink, on_record=steps.record)
    try:
        options = {name: getattr(args, name) for name in run_options()}
        report = run_scenario(
            spec,
            args.seed,
            args.mode,
            trace=trace,
            gui=args.gui,
            options=options,
            frame_sink=outputs.frames if outputs.wanted else None,
            on_plan=lambda plan: steps.start(plan_length(plan)),
        )
    except (SetupError, SymbolTableError) as error:
        _write_outputs(outputs, spec, trace, args, "failed", str(error))
        raise CliError(str(error), EXIT_BAD_INPUT) from None
    except (KeyboardInterrupt, SystemExit):  # Ctrl-C, or SIGTERM (cli.py)
        _write_outputs(outputs, spec, trace, args, "interrupted", "interrupted")
        raise
    finally:
        steps.close()
    return report, trace


def goal_summary(goal: Sequence[GoalAtom], listed: int = 4) -> str:
    """Return how the goal atoms are known, each (up to ``listed``) or counted.

    >>> goal_summary([GoalAtom("near b", "assumed", "effect")])
    '(near b) assumed'
    >>> goal_summary([GoalAtom(f"done b{i}", "assumed", "effect") for i in range(5)])
    '5 atoms: 5 assumed'
    """
    if len(goal) <= listed:
        return ", ".join(
            f"({g.atom}) {g.status}" + ("" if g.holds else f", holds: {g.holds}")
            for g in goal
        )
    counts = Counter(g.status for g in goal)
    parts = ", ".join(f"{counts[s]} {s}" for s in STATUSES if counts[s])
    return f"{len(goal)} atoms: {parts}"
