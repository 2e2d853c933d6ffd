"""``anchorplan bench detector``: the pixel detector against the id buffer.

Per scenario world, over fresh seeds (from 30000, never trained or calibrated
on): precision and recall per sensor and class, the calibration's coverage
(the share of correct detections whose position error lies inside the
reported 95% ellipse), and the detector's CPU time per image beside the
oracle's (see :mod:`worlds.detector_score`).
"""

from __future__ import annotations

import argparse
import json

from executor import arguments
from executor.errors import CliError

HELP = "pixel detector precision/recall per class, calibration coverage, speed"

#: The scenario worlds scored, with their parameters.
WORLDS: dict[str, dict[str, object]] = {
    "suitcase": {},
    "coffee": {},
    "library": {"n": 20},
    "traffic": {},
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options."""
    add = arguments.add_number
    add(parser, "--seeds", arguments.count(1, 1000), 10, "world seeds a world")
    add(parser, "--views", arguments.count(1, 100), 10, "head views a seed")
    parser.add_argument(
        "--worlds", default=",".join(WORLDS), help="comma-separated worlds"
    )
    add(
        parser,
        "--first-seed",
        arguments.seed,
        None,
        "first world seed",
        shown_default="30000",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    """Score each world's pixel detector and print the table."""
    from executor.commands.experiment_detector import world_names

    names = world_names(args.worlds, WORLDS, "bench detector")
    if args.seeds < 1 or args.views < 1:
        raise CliError("bench detector: --seeds and --views must be >= 1")
    given = args.first_seed
    if given is not None and given + args.seeds - 1 > arguments.MAX_SEED:
        raise CliError(
            f"bench detector: --first-seed {given} with --seeds {args.seeds} goes "
            f"past the last seed, {arguments.MAX_SEED}"
        )
    import worlds
    from worlds.detector_score import score, summary
    from worlds.detector_training import BENCH_SEEDS

    first = BENCH_SEEDS if given is None else given

    rows = []
    for name in names:
        world = worlds.make_world(name, seed=first, detector="pixels", **WORLDS[name])
        with world:
            detector = world._pixels
            assert detector is not None
            rows.append(
                summary(
                    score(world, detector, range(first, first + args.seeds), args.views)
                )
            )
    if args.json:
        print(json.dumps({"first_seed": first, "seeds": args.seeds, "worlds": rows}))
        return 0
    print(
        f"pixel detector against the id buffer, seeds {first}-{first + args.seeds - 1}"
        f", {args.views} head views a seed (+ hand camera)"
    )
    print(
        f"{'world':<9} {'sensor/class':<20} {'det':>5} {'prec':>6} {'obj':>5} "
        f"{'recall':>6} {'cover95':>7}"
    )
    for row in rows:
        for key, c in row["classes"].items():  # type: ignore[attr-defined]
            cover = "-" if c["coverage"] is None else f"{c['coverage']:.3f}"
            print(
                f"{row['world']:<9} {key:<20} {c['detections']:>5} "
                f"{c['precision']:>6.3f} {c['objects']:>5} {c['recall']:>6.3f} "
                f"{cover:>7}"
            )
        print(
            f"{row['world']:<9} {row['images']} images; detector "
            f"{row['pixel_ms']} ms an image (oracle {row['oracle_ms']} ms)"
        )
    return 0
