"""``anchorplan bench executor``: executor overhead per plan step (target <= 5 ms)."""

from __future__ import annotations

import argparse
import json

from executor import arguments

HELP = "executor overhead per plan step, world and planning time excluded"

#: The most boxes in the chain plan, and repetitions.
MAX_BOXES = 1000
MAX_RUNS = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--json``, ``--boxes`` and ``--runs``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add = arguments.add_number
    add(parser, "--boxes", arguments.count(2, MAX_BOXES), 3, "boxes in the chain plan")
    add(parser, "--runs", arguments.count(1, MAX_RUNS), 50, "repetitions")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print its figures."""
    from executor.bench import run_bench
    from executor.errors import CliError

    try:
        result = run_bench(args.boxes, args.runs)
    except ValueError as error:
        raise CliError(str(error)) from None
    if args.json:
        print(
            json.dumps({"overhead_ms_per_step": round(result.overhead_ms_per_step, 4)})
        )
    else:
        print(
            f"{result.steps} steps in {result.runs} runs: "
            f"{result.overhead_ms_per_step:.3f} ms executor overhead per step "
            f"(total {result.total_s:.3f} s, world {result.world_s:.3f} s)"
        )
    return 0
