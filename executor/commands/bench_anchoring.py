"""``anchorplan bench anchoring [--json]``: time one anchoring cycle, N = 10..1000."""

from __future__ import annotations

import argparse
import json

from executor import arguments

HELP = "time one anchoring cycle (fuzzy match, gate, assign, Kalman update)"

#: The most anchors and percepts in one cycle (the match is N x N), and repeats.
MAX_SIZE = 10_000
MAX_REPEATS = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of the anchoring benchmark."""
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    size = arguments.count(1, MAX_SIZE)
    parser.add_argument(
        "--sizes",
        type=size,
        nargs="+",
        default=None,
        metavar="N",
        help=f"numbers of anchors and percepts, each {size.bounds()} (default: 10 "
        "100 1000)",
    )
    repeats = arguments.count(1, MAX_REPEATS)
    arguments.add_number(
        parser,
        "--repeats",
        repeats,
        None,
        "timed repeats per size",
        shown_default="by size",
    )
    arguments.add_seed(parser, "seed of the scene")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print a table, or JSON with ``--json``."""
    from anchoring.bench import DEFAULT_SIZES, run_benchmark

    sizes = list(DEFAULT_SIZES) if args.sizes is None else args.sizes
    figures = run_benchmark(sizes, args.repeats, args.seed)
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
