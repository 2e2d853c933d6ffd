"""``anchorplan experiment nose``, the coffee scenario's command: train the smell grounding.

The coffee record declares it (``Scenario.commands``); the CLI makes the
sub-command from :func:`add_arguments` and :func:`run`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from executor.errors import EXIT_OK, CliError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment nose``."""
    parser.add_argument("--seed", type=int, default=0, help="collection seed")
    parser.add_argument(
        "--worlds",
        type=int,
        default=36,
        help="coffee worlds (sensor units) at each noise scale",
    )
    parser.add_argument(
        "--noise-scales",
        type=float,
        nargs="+",
        metavar="K",
        default=None,
        help="sensor noise scales to collect at (default 1 1.5 2 2.5 3)",
    )
    parser.add_argument("--per-world", type=int, default=20, help="readings per world")
    parser.add_argument(
        "--out",
        metavar="FILE.json",
        help="write the model here (the coffee scenario reads "
        "worlds/coffee/smell_model.json)",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    """Train, print the report and write the model if asked.

    Raises:
        CliError: On bad settings or an ``--out`` that cannot be written (exit 2).
    """
    from executor.scenarios.coffee.nose import train_command as train

    out = Path(args.out) if args.out else None
    if out is not None and (out.is_dir() or not out.resolve().parent.is_dir()):
        raise CliError(f"experiment nose: cannot write --out {args.out!r}")
    try:
        if args.noise_scales is None:
            result = train(args.seed, args.worlds, args.per_world, out)
        else:
            scales = tuple(args.noise_scales)
            result = train(args.seed, args.worlds, args.per_world, out, scales)
    except ValueError as error:
        raise CliError(f"experiment nose: {error}") from None
    except OSError as error:
        raise CliError(f"experiment nose: cannot write {args.out}: {error}") from None
    if args.json:
        print(json.dumps(result.report.to_json()))
    else:
        print(result.text())
        if out is not None:
            print(f"wrote {out}")
    return EXIT_OK
