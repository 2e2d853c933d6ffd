"""``anchorplan validate``: execute a JSON plan in every initial world of a problem."""

from __future__ import annotations

import argparse
from pathlib import Path

import planner
from executor.commands.plan import load_problem
from executor.errors import EXIT_FAILED, EXIT_OK, CliError

HELP = "check a JSON conditional plan against every initial world of a problem"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``anchorplan validate``."""
    parser.add_argument("domain", help="domain file")
    parser.add_argument("problem", help="problem file")
    parser.add_argument(
        "plan", help="plan file (JSON, as written by `anchorplan plan --format json`)"
    )
    parser.add_argument(
        "--max-worlds", type=int, default=1 << 16, help="sample beyond this"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the world sample")


def run(args: argparse.Namespace) -> int:
    """Validate and print one summary line (and the first bad step)."""
    if args.max_worlds < 1:
        raise CliError(f"--max-worlds must be at least 1, got {args.max_worlds}")
    problem = load_problem(args.domain, args.problem)
    try:
        text = Path(args.plan).read_text()
    except OSError as error:
        raise CliError(f"{args.plan}: {error.strerror}") from None
    except UnicodeDecodeError:
        raise CliError(f"{args.plan}: not a text file (a JSON plan is)") from None
    try:
        plan = planner.plan_from_document(text)
    except planner.PlanFormatError as error:
        raise CliError(f"{args.plan}: {error}") from None
    try:
        task = planner.ground(problem)
    except planner.GroundingError as error:
        raise CliError(f"unsupported problem: {error}") from None
    report = planner.validate(task, plan, max_worlds=args.max_worlds, seed=args.seed)
    scope = (
        f"a sample of {report.checked}" if report.sampled else f"all {report.checked}"
    )
    if report.valid and report.failed:
        print(
            f"valid: of {scope} of {report.total_worlds} worlds, {report.reached} reach "
            f"the goal and {report.failed} end in (:fail), where no plan exists"
        )
        return EXIT_OK
    if report.valid and report.cross_check == "none":
        print(
            f"valid at the belief level (exact for all {report.total_worlds} worlds); "
            "no world executed"
        )
        return EXIT_OK
    if report.valid:
        print(
            f"valid: the goal is reached in {scope} of {report.total_worlds} worlds, "
            "and at the belief level"
        )
        return EXIT_OK
    first = report.first_failure()
    assert first is not None
    worlds = len({f.world for f in report.failures})
    where = (
        f"step {first.step} ({first.action})"
        if first.action
        else f"after step {first.step}"
    )
    if not report.failures:  # the belief-level check alone found it
        print(f"invalid at the belief level; first bad step: {where}: {first.reason}")
        return EXIT_FAILED
    print(
        f"invalid: fails in {worlds} of {scope} worlds; first bad step: {where}: {first.reason}"
    )
    return EXIT_FAILED
