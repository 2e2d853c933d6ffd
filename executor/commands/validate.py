"""``anchorplan validate``: execute a plan file in every initial world of a problem."""

from __future__ import annotations

import argparse
import sys
import time

import planner
from executor import arguments
from executor.commands.plan import load_problem
from executor.errors import EXIT_FAILED, EXIT_OK, EXIT_TIMEOUT, CliError
from planner.deadline import DeadlineReached, time_limit
from planner.reading.files import FileTextError, read_text

HELP = "check a conditional plan file against every initial world of a problem"

#: The most initial worlds executed one by one.
MAX_WORLDS = 1 << 20

#: Seconds a validation may take unless told (reading the files included).
TIMEOUT = 600


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``anchorplan validate``."""
    parser.add_argument("domain", type=arguments.file_name, help="domain file")
    parser.add_argument("problem", type=arguments.file_name, help="problem file")
    parser.add_argument(
        "plan",
        type=arguments.file_name,
        help="plan file in any form `anchorplan plan --format` writes (json, lisp, "
        "tree, dot), at any depth",
    )
    worlds = arguments.count(1, MAX_WORLDS)
    what = "initial worlds executed one by one; a sample of this many beyond it"
    arguments.add_number(parser, "--max-worlds", worlds, 1 << 16, what)
    arguments.add_seed(parser, "seed of the world sample")
    arguments.add_number(
        parser,
        "--timeout",
        arguments.seconds,
        TIMEOUT,
        "seconds for the whole job, reading the files included (exit 4 when reached)",
        metavar="S",
    )


def run(args: argparse.Namespace) -> int:
    """Validate and print one summary line (and the first bad step).

    ``--timeout`` covers reading the files (a pipe no one writes to, a device
    that never ends) as well as the validation.
    """
    started = time.monotonic()
    try:
        with time_limit(started + args.timeout):
            return _validate(args)
    except DeadlineReached:
        print(
            f"anchorplan: timeout: time limit reached ({args.timeout:g} s)",
            file=sys.stderr,
        )
        return EXIT_TIMEOUT


def _validate(args: argparse.Namespace) -> int:
    problem = load_problem(args.domain, args.problem)
    try:
        text = read_text(args.plan)
    except FileTextError as error:
        raise CliError(str(error)) from None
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
