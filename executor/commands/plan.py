"""``anchorplan plan``: a conditional plan for a PDDL problem (default: the suitcase scenario)."""

from __future__ import annotations

import argparse
import math
import sys
import time

import planner
from executor import arguments
from executor.errors import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_TIMEOUT,
    EXIT_UNSOLVABLE,
    CliError,
    one_line,
)
from planner.deadline import DeadlineReached, time_limit

HELP = "compute a conditional plan for a PDDL domain and problem"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``anchorplan plan``."""
    parser.add_argument(
        "domain",
        nargs="?",
        type=arguments.file_name,
        help="domain file (default: the suitcase scenario)",
    )
    parser.add_argument(
        "problem", nargs="?", type=arguments.file_name, help="problem file"
    )
    add_engine_argument(parser)
    arguments.add_number(
        parser,
        "--timeout",
        arguments.seconds,
        60,
        "seconds for the whole job, reading the files included (exit 4 when reached)",
        metavar="S",
    )
    parser.add_argument(
        "--format", choices=planner.FORMATS, default="tree", help="output form"
    )
    parser.add_argument(
        "--allow-fail",
        action="store_true",
        help="end in (:fail) where the worlds admit no plan, instead of giving up",
    )


def add_engine_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--engine``, its values listed (an engine not installed exits 2)."""
    names = list(planner.ENGINES)
    parser.add_argument(
        "--engine",
        choices=names,
        default=planner.DEFAULT_ENGINE,
        metavar="NAME",
        help=f"classical engine: {', '.join(names)} (default %(default)s; one "
        "that is not installed is refused)",
    )


def problem_files(domain: str | None, problem: str | None) -> tuple[str, str]:
    """Return the files named on the command line (or the default scenario's)."""
    if (domain is None) != (problem is None):
        raise CliError(
            "give both DOMAIN and PROBLEM, or neither (the suitcase scenario)"
        )
    if domain is None or problem is None:
        # Only the default needs the scenario registry (not paid when files are given).
        from executor.scenarios_pddl import DEFAULT_SCENARIO, scenario_files

        d, p = scenario_files(DEFAULT_SCENARIO)
        return str(d), str(p)
    return domain, problem


def load_problem(domain: str | None, problem: str | None):  # type: ignore[no-untyped-def]
    """Read the problem named on the command line (or the default scenario's)."""
    try:
        return planner.read_problem(*problem_files(domain, problem))
    except planner.PddlError as error:
        raise CliError(str(error), EXIT_BAD_INPUT) from None


def plan_problem(args: argparse.Namespace) -> planner.PlanResult:
    """Read and solve the problem of ``args``; bad input becomes a :class:`CliError`.

    ``--timeout`` covers reading, grounding and translation, not only the search.
    """
    started = time.monotonic()  # before the planner is imported: that counts too
    if not math.isfinite(args.timeout) or not 0 < args.timeout <= arguments.MAX_SECONDS:
        raise CliError(
            f"--timeout must be {arguments.seconds.bounds()} seconds, got {args.timeout}"
        )
    domain, problem = problem_files(args.domain, args.problem)
    try:
        with time_limit(started + args.timeout):  # importing the planner counts too
            return planner.solve_files(
                domain,
                problem,
                engine=args.engine,
                timeout=args.timeout,
                started=started,
                allow_fail=getattr(args, "allow_fail", False),
            )
    except DeadlineReached:
        return planner.PlanResult(
            planner.Status.TIMEOUT,
            args.engine,
            time.monotonic() - started,
            message=f"time limit reached ({args.timeout:g} s)",
        )
    except planner.PddlError as error:
        raise CliError(str(error), EXIT_BAD_INPUT) from None
    except planner.EngineUnavailable as error:
        raise CliError(str(error), EXIT_BAD_INPUT) from None
    except planner.GroundingError as error:
        raise CliError(f"unsupported problem: {error}", EXIT_BAD_INPUT) from None


def run(args: argparse.Namespace) -> int:
    """Plan and print the result in the chosen format."""
    result = plan_problem(args)
    if args.format == "json":
        print(planner.json_text(planner.result_to_json(result)))
    elif result.status is planner.Status.SOLVED:
        text = {
            "tree": planner.to_tree,
            "lisp": planner.to_lisp,
            "dot": planner.to_dot,
        }[args.format](result.plan)
        print(text)
    if result.status is planner.Status.SOLVED:
        if args.format != "json":
            print(
                f"; solved in {result.time_s:.3f} s: {result.nodes} nodes, "
                f"{result.sensing} sensing, depth {result.depth}, "
                f"{result.classical_calls} classical calls, {result.searched} "
                f"searched in-process, {result.worlds} worlds"
                + (
                    f", {result.failed_worlds} of them end in (:fail)"
                    if result.failed_worlds
                    else ""
                ),
                file=sys.stderr,
            )
        return EXIT_OK
    if result.status is planner.Status.TIMEOUT:
        print(f"anchorplan: timeout: {one_line(result.message)}", file=sys.stderr)
        return EXIT_TIMEOUT
    if result.status is planner.Status.UNSOLVABLE:
        print(f"anchorplan: {one_line(result.message)}", file=sys.stderr)
        return EXIT_UNSOLVABLE
    print(f"anchorplan: error: {one_line(result.message)}", file=sys.stderr)
    return EXIT_BAD_INPUT
