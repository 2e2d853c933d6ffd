"""``anchorplan run SCENARIO``: plan a scenario and carry the plan out in its world."""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from collections.abc import Sequence
from typing import IO, TYPE_CHECKING, Any

from executor.context import MODES
from executor.core.outcome import STATUSES, GoalAtom
from executor.errors import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK, CliError
from executor.progress import StepProgress
from executor.report.outputs import OutputError, Outputs, scenario_figures
from executor.scenario import RUN_OPTIONS, RunOption, Scenario, SummaryLines, load
from executor.scenarios import SCENARIOS
from executor.trace import Trace

if TYPE_CHECKING:
    import planner
    from executor.runner import RunReport

#: Plans at least this long (e.g. the library's 3 books) get a progress bar.
LONG_PLAN = 24

HELP = "run a scenario: plan, anchor every symbol, execute (suitcase, coffee, ...)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the scenario, seed, mode and output options."""
    parser.add_argument("scenario", metavar="SCENARIO", help=", ".join(SCENARIOS))
    parser.add_argument("--seed", type=int, default=0, help="world seed (default 0)")
    parser.add_argument("--mode", choices=MODES, default="absolute")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--trace", metavar="FILE", help="write the trace (JSON lines)")
    parser.add_argument("--gui", action="store_true", help="open the pybullet GUI")
    parser.add_argument(
        "--report", metavar="FILE.html", help="write a self-contained HTML report"
    )
    parser.add_argument(
        "--mcap", metavar="FILE.mcap", help="write an MCAP recording (Foxglove)"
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
                flag, dest=name, type=option.type, metavar=option.metavar, help=text
            )


def run_options() -> dict[str, RunOption]:
    """Return every run option a scenario takes: each scenario's own, then the knobs.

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
    return {**options, **RUN_OPTIONS}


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
    except OSError as error:
        raise CliError(f"cannot write the report: {error}") from None
    for path in written:
        print(f"anchorplan: wrote {path} ({status})", file=sys.stderr)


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
    outputs = Outputs(report=args.report, mcap=args.mcap)
    try:
        outputs.check()
    except OutputError as error:
        raise CliError(str(error), EXIT_BAD_INPUT) from None
    # The simulator is imported only by the commands that simulate.
    from executor.errors import SetupError
    from executor.runner import run_scenario
    from executor.symbols import SymbolTableError

    sink: IO[str] | None = None
    try:
        if args.trace:
            try:
                # Line-buffered: each record is in the file as it happens (a trace
                # is read while the run goes on, `tail -f`, and kept if it is killed).
                sink = open(args.trace, "w", encoding="utf-8", buffering=1)  # noqa: SIM115
            except OSError as error:
                raise CliError(f"cannot write trace {args.trace}: {error}") from None
        steps = StepProgress(f"{args.scenario}: plan steps", minimum=LONG_PLAN)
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
    finally:
        if sink is not None:
            sink.close()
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
    if not report.success:
        if args.json:
            print(f"anchorplan: run failed: {report.reason}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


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
