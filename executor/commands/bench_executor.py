"""``anchorplan bench executor``: executor overhead per plan step (target <= 5 ms)."""

from __future__ import annotations

import argparse
import json

HELP = "executor overhead per plan step, world and planning time excluded"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--json``, ``--boxes`` and ``--runs``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--boxes", type=int, default=3, help="boxes in the chain plan")
    parser.add_argument("--runs", type=int, default=50, help="repetitions")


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
