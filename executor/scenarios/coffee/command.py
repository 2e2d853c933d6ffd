"""``anchorplan experiment nose``, the coffee scenario's command: train the smell grounding.

The coffee record declares it (``Scenario.commands``); the CLI makes the
sub-command from :func:`add_arguments` and :func:`run`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from executor import arguments
from executor.errors import EXIT_OK, CliError
from worlds.knobs import KNOB

#: The most coffee worlds and readings per world a training collects.
MAX_WORLDS = 1000
MAX_PER_WORLD = 1000

#: The flags that set each of the training's settings (named in its messages).
FLAGS = {
    "seed": "--seed",
    "worlds": "--worlds",
    "per_world": "--per-world",
    "noise_scales": "--noise-scales",
}

#: A noise scale to collect at (> 0, at most the knob's bound).
NOISE_SCALE = arguments.Number(float, 0.0, KNOB["noise_scale"].high, low_open=True)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment nose``."""
    add = arguments.add_number
    arguments.add_seed(parser, "collection seed")
    worlds = arguments.count(1, MAX_WORLDS)
    add(parser, "--worlds", worlds, 36, "coffee worlds (sensor units) per noise scale")
    parser.add_argument(
        "--noise-scales",
        type=NOISE_SCALE,
        nargs="+",
        metavar="K",
        default=None,
        help="sensor noise scales to collect at, each "
        f"{NOISE_SCALE.bounds()} (default 1 1.5 2 2.5 3)",
    )
    per_world = arguments.count(2, MAX_PER_WORLD)
    what = "readings per world (a training fold needs 5 of each odour)"
    add(parser, "--per-world", per_world, 20, what)
    parser.add_argument(
        "--out",
        type=arguments.file_name,
        metavar="FILE.json",
        help="write the model here (the coffee scenario reads "
        "worlds/coffee/smell_model.json)",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    """Train, print the report and write the model if asked.

    Raises:
        CliError: On bad settings or an ``--out`` that cannot be written (exit 2),
            checked before anything is collected.
    """
    from executor.output_files import OutputError, check_output

    out = Path(args.out) if args.out is not None else None
    if out is not None:
        try:
            check_output(out, "--out")
        except OutputError as error:
            raise CliError(f"experiment nose: {error}") from None
    from executor.scenarios.coffee.nose import NOISE_SCALES
    from executor.scenarios.coffee.nose import train_command as train

    scales = NOISE_SCALES if args.noise_scales is None else tuple(args.noise_scales)
    try:
        result = train(args.seed, args.worlds, args.per_world, out, scales, FLAGS)
    except ValueError as error:
        raise CliError(f"experiment nose: {error}") from None
    except OSError as error:
        raise CliError(
            f"experiment nose: cannot write --out {args.out!r}: "
            f"{error.strerror or error}"
        ) from None
    if args.json:
        print(json.dumps(result.report.to_json()))
    else:
        print(result.text())
        if out is not None:
            print(f"wrote {out}")
    return EXIT_OK
