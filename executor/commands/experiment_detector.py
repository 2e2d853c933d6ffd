"""``anchorplan experiment detector``: train the pixel detector and calibrate it.

For every world with a pixel detector: render labelled views (world seeds from
10000, the evaluator's id buffer labels each region), fit the region classifier
and report its grouped 5-fold cross-validated accuracy; then run the trained
detector over fresh seeds (from 20000) and fit the calibration table. Writes
``worlds/detector_model.json`` and ``worlds/detector_calibration.json`` (or the
files given).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from executor import arguments
from executor.errors import EXIT_BAD_INPUT, EXIT_OK, CliError

HELP = (
    "train the pixel detector's region classifiers on rendered scenes, calibrate "
    "its errors against truth, write the model and the calibration table"
)

#: Worlds with a pixel detector, and the parameters they are trained with.
TRAINED: dict[str, dict[str, object]] = {
    "suitcase": {},
    "coffee": {},
    "library": {"n": 20},
    "traffic": {},
    "clutter": {},
}


def add_detector_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``experiment detector``."""
    add = arguments.add_number
    add(parser, "--seeds", arguments.count(2, 1000), 16, "world seeds per use")
    add(parser, "--views", arguments.count(1, 100), 10, "head views per seed")
    parser.add_argument(
        "--worlds",
        default=",".join(TRAINED),
        help=f"comma-separated worlds (default {','.join(TRAINED)})",
    )
    parser.add_argument("--model", metavar="FILE.json", help="write the model here")
    parser.add_argument(
        "--calibration", metavar="FILE.json", help="write the calibration here"
    )
    parser.add_argument(
        "--keep-model",
        action="store_true",
        help="calibrate the shipped classifiers again without retraining them",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")


def run_detector(args: argparse.Namespace) -> int:
    """Train and calibrate every world's detector; print the report.

    Raises:
        CliError: On bad settings (exit 2).
    """
    import worlds
    from worlds.calibration import CALIBRATION_FILE, Calibration, ClassCalibration
    from worlds.classifier import MODEL_FILE, load_classifiers
    from worlds.detector_fit import calibrate, train_classifier
    from worlds.detector_training import CALIBRATION_SEEDS, TRAIN_SEEDS

    names = [n for n in args.worlds.split(",") if n]
    unknown = sorted(set(names) - set(TRAINED))
    if unknown or not names:
        raise CliError(
            f"experiment detector: unknown --worlds {unknown}; known: {list(TRAINED)}",
            EXIT_BAD_INPUT,
        )
    if args.seeds < 2 or args.views < 1:
        raise CliError(
            "experiment detector: --seeds >= 2, --views >= 1", EXIT_BAD_INPUT
        )
    model_path = Path(args.model) if args.model else MODEL_FILE
    calibration_path = Path(args.calibration) if args.calibration else CALIBRATION_FILE
    models: dict[str, object] = {}
    entries: dict[str, ClassCalibration] = {}
    report: dict[str, dict[str, Any]] = {}
    for name in names:
        world = worlds.make_world(name, seed=0, detector="oracle", **TRAINED[name])
        with world:
            if args.keep_model:
                classifier = load_classifiers(model_path)[name]
                training = None
            else:
                classifier, training = train_classifier(
                    world, range(TRAIN_SEEDS, TRAIN_SEEDS + args.seeds), args.views
                )
            found, samples = calibrate(
                world,
                classifier,
                range(CALIBRATION_SEEDS, CALIBRATION_SEEDS + args.seeds),
                args.views,
            )
        models[name] = classifier.to_json()
        entries.update(found)
        report[name] = {"calibration_errors": len(samples)}
        if training is not None:
            report[name].update(
                regions=training.regions,
                images=training.images,
                classes=training.classes,
                cv_accuracy=round(training.cv_accuracy, 4),
                cv_recall={c: round(v, 4) for c, v in training.cv_per_class.items()},
            )
    old = {}
    if model_path.is_file():
        old = json.loads(model_path.read_text(encoding="utf-8")).get("worlds", {})
    model_path.write_text(
        json.dumps({"worlds": {**old, **models}}, indent=1) + "\n", encoding="utf-8"
    )
    table = Calibration(entries)
    if calibration_path.is_file():
        from worlds.calibration import load_calibration

        kept = {
            k: v
            for k, v in load_calibration(calibration_path).entries.items()
            if k.split("/")[0] not in names
        }
        table = Calibration({**kept, **entries})
    calibration_path.write_text(
        json.dumps(table.to_json(), indent=1) + "\n", encoding="utf-8"
    )
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for name, row in report.items():
            line = f"{name}: {row['calibration_errors']} calibration errors"
            if "cv_recall" in row:
                recall = ", ".join(f"{c} {v:.3f}" for c, v in row["cv_recall"].items())
                line += (
                    f"; {row['regions']} regions in {row['images']} images, "
                    f"cross-validated accuracy {row['cv_accuracy']:.4f} ({recall})"
                )
            print(line)
        print(f"wrote {model_path} and {calibration_path}")
    return EXIT_OK
