"""``anchorplan scenarios``: list the scenarios ``anchorplan run`` knows."""

from __future__ import annotations

import argparse

from executor.scenarios import SCENARIOS

HELP = "list the scenarios, one line each"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Take no options."""


def run(args: argparse.Namespace) -> int:
    """Print one line per scenario."""
    width = max(len(name) for name in SCENARIOS)
    for name, spec in SCENARIOS.items():
        options = "".join(f" [--{o.replace('_', '-')}]" for o in spec.options)
        print(f"{name:<{width}}  {spec.help}{options}")
    return 0
