"""``anchorplan bench relations [--json]``: re-anchoring a relation net after a move.

The benchmark is :mod:`anchoring.relations.bench` (imported once the flags are
read: it loads networkx and SciPy).
"""

from __future__ import annotations

import argparse
import json

from executor import arguments

HELP = "time re-anchoring N = 10, 100, 1000 related objects after a robot move"

#: The most timed runs per N.
MAX_REPEATS = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of the re-anchoring benchmark."""
    parser.add_argument("--json", action="store_true", help="print JSON")
    repeats = arguments.count(1, MAX_REPEATS)
    arguments.add_number(parser, "--repeats", repeats, 20, "timed runs per N")
    arguments.add_seed(parser, "random seed")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print its figures (JSON with ``--json``)."""
    from anchoring.relations.bench import benchmark_reanchor, format_results

    result = benchmark_reanchor(repeats=args.repeats, seed=args.seed)
    print(json.dumps(result, indent=2) if args.json else format_results(result))
    return 0
