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
from executor.output_files import OutputError, check_distinct, check_output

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
    parser.add_argument(
        "--model",
        type=arguments.file_name,
        metavar="FILE.json",
        help="write the model here (with --keep-model: read it from here too)",
    )
    parser.add_argument(
        "--calibration",
        type=arguments.file_name,
        metavar="FILE.json",
        help="write the calibration here",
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
        CliError: On bad settings, outputs that cannot be written or a
            ``--keep-model`` model that cannot be read (exit 2), before
            anything is rendered.
    """
    names = world_names(args.worlds, TRAINED, "experiment detector")
    if args.seeds < 2 or args.views < 1:
        raise CliError(
            "experiment detector: --seeds >= 2, --views >= 1", EXIT_BAD_INPUT
        )
    model_path, calibration_path, kept_models = _outputs(args, names)
    import worlds
    from worlds.calibration import Calibration, ClassCalibration
    from worlds.detector_fit import calibrate, train_classifier
    from worlds.detector_training import CALIBRATION_SEEDS, TRAIN_SEEDS

    models: dict[str, object] = {}
    entries: dict[str, ClassCalibration] = {}
    report: dict[str, dict[str, Any]] = {}
    for name in names:
        world = worlds.make_world(name, seed=0, detector="oracle", **TRAINED[name])
        with world:
            if args.keep_model:
                classifier = kept_models[name]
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


def _outputs(
    args: argparse.Namespace, names: list[str]
) -> tuple[Path, Path, dict[str, Any]]:
    """Return the model's and the calibration's paths, and the models kept.

    Raises:
        CliError: For outputs that cannot be written, or a ``--keep-model``
            model file that cannot be read or lacks a world of ``names``.
    """
    from worlds.calibration import CALIBRATION_FILE
    from worlds.classifier import MODEL_FILE, load_classifiers

    model_path = Path(args.model) if args.model else MODEL_FILE
    calibration_path = Path(args.calibration) if args.calibration else CALIBRATION_FILE
    try:
        check_distinct({"--model": model_path, "--calibration": calibration_path})
        check_output(model_path, "--model")
        check_output(calibration_path, "--calibration")
    except OutputError as error:
        raise CliError(f"experiment detector: {error}") from None
    kept_models: dict[str, Any] = {}
    if args.keep_model:
        try:
            kept_models = load_classifiers(model_path)
        except ValueError as error:
            raise CliError(f"experiment detector: --model: {error}") from None
        missing = [n for n in names if n not in kept_models]
        if missing:
            raise CliError(
                f"experiment detector: --keep-model: {model_path} holds no model of "
                f"{', '.join(missing)}"
            )
    return model_path, calibration_path, kept_models


def world_names(
    text: str, known: dict[str, dict[str, object]], command: str
) -> list[str]:
    """Return the worlds a ``--worlds`` list names, each known, none empty.

    >>> world_names("suitcase,coffee", {"suitcase": {}, "coffee": {}}, "bench")
    ['suitcase', 'coffee']

    Raises:
        CliError: For an empty name (``suitcase,``), an unknown one, or none.
    """
    names = text.split(",")
    if not text or "" in names:
        raise CliError(
            f"{command}: --worlds {text!r} has an empty name; give names "
            f"separated by commas, of {', '.join(known)}"
        )
    unknown = [n for n in names if n not in known]
    if unknown:
        raise CliError(
            f"{command}: unknown --worlds {unknown[0]!r}; known: {', '.join(known)}"
        )
    return list(dict.fromkeys(names))
