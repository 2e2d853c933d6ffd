"""``anchorplan bench anchoring [--json]``: time one anchoring cycle, N = 10..1000."""

from __future__ import annotations

import argparse
import json

from anchoring.bench import DEFAULT_SIZES, run_benchmark
from executor.errors import EXIT_BAD_INPUT, CliError

HELP = "time one anchoring cycle (fuzzy match, gate, assign, Kalman update)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of the anchoring benchmark."""
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        default=list(DEFAULT_SIZES),
        metavar="N",
        help="numbers of anchors and percepts (default: 10 100 1000)",
    )
    parser.add_argument(
        "--repeats", type=int, default=None, help="timed repeats per size"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the scene")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print a table, or JSON with ``--json``."""
    if any(n < 1 for n in args.sizes):
        raise CliError(f"--sizes must be positive, got {args.sizes}", EXIT_BAD_INPUT)
    if args.repeats is not None and args.repeats < 1:
        raise CliError(
            f"--repeats must be positive, got {args.repeats}", EXIT_BAD_INPUT
        )
    figures = run_benchmark(args.sizes, args.repeats, args.seed)
    if args.json:
        print(json.dumps(figures))
        return 0
    print(
        f"{'N':>6} {'cycle ms':>10} {'(cpu)':>8} {'(min)':>8} {'full ms':>10} "
        f"{'(cpu)':>8} {'correct':>8} {'repeats':>8}"
    )
    for row in figures["results"]:
        print(
            f"{row['n']:>6} {row['cycle_ms']:>10.3f} {row['cycle_cpu_ms']:>8.3f} "
            f"{row['cycle_min_ms']:>8.3f} "
            f"{row['full_ms']:>10.2f} {row['full_cpu_ms']:>8.2f} "
            f"{row['correct']:>8.3f} {row['repeats']:>8}"
        )
    return 0
