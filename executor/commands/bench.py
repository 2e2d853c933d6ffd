"""``anchorplan bench TARGET``: benchmark scripts that print figures."""

from __future__ import annotations

import argparse
import importlib

HELP = "run a benchmark and print its figures (planner, perception, relations, ...)"

#: Benchmark target -> module path; each module has ``add_arguments`` and ``run``.
TARGETS: dict[str, str] = {
    "planner": "executor.commands.bench_planner",
    "perception": "executor.commands.bench_perception",
    "detector": "executor.commands.bench_detector",
    "relations": "executor.commands.bench_relations",
    "anchoring": "executor.commands.bench_anchoring",
    "executor": "executor.commands.bench_executor",
}


def add_arguments(parser: argparse.ArgumentParser, only: str | None = None) -> None:
    """Add one sub-parser per benchmark target.

    Args:
        parser: The ``bench`` parser.
        only: The target about to run: only its module is imported (the others
            get a bare entry); None, or a word that is no target, imports all.
    """
    sub = parser.add_subparsers(dest="target", metavar="TARGET", required=True)
    for name, path in TARGETS.items():
        if only in TARGETS and name != only:
            sub.add_parser(name)
            continue
        module = importlib.import_module(path)
        target_parser = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(target_parser)
        target_parser.set_defaults(_bench_module=module)


def run(args: argparse.Namespace) -> int:
    """Run the chosen benchmark target."""
    return int(args._bench_module.run(args))
