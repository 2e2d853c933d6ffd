"""The learned nose end to end: shipped model, held-out calibration, wiring, CLI."""

import copy
import json

import numpy as np
import pytest

import anchoring
import worlds.coffee.scenario as coffee_scenario
from anchoring.smell import load_model, to_json
from anchoring.smell_training import brier, calibration_error, reliability
from executor.cli import main
from executor.percepts import convert
from executor.scenarios.coffee.nose import (
    DEFAULT_SEED,
    UNDECIDED,
    NoseSettings,
    train_nose,
)
from executor.skills import truth_of
from executor.symbols import SymbolTableError, symbol_table
from worlds import MoveTo, NoseRequest, Pose2D, make_world
from worlds.coffee import DESCRIPTIONS, GROUNDING, SMELL_MODEL
from worlds.coffee.readings import collect_air, collect_readings
from worlds.nose import ATTRIBUTES


def assert_same_tree(ours: object, theirs: object, path: str = "") -> None:
    """Assert two JSON trees are equal, their floats to a relative 1e-6."""
    if isinstance(theirs, dict):
        assert isinstance(ours, dict) and ours.keys() == theirs.keys(), path
        for key, value in theirs.items():
            assert_same_tree(ours[key], value, f"{path}.{key}")
    elif isinstance(theirs, list):
        assert isinstance(ours, list) and len(ours) == len(theirs), path
        for i, (a, b) in enumerate(zip(ours, theirs, strict=True)):
            assert_same_tree(a, b, f"{path}[{i}]")
    elif isinstance(theirs, float):
        assert ours == pytest.approx(theirs, rel=1e-6, abs=1e-12), path
    else:
        assert ours == theirs, path


@pytest.fixture(scope="module")
def shipped():
    return load_model(SMELL_MODEL, ATTRIBUTES)


def test_retraining_with_the_default_seed_reproduces_the_shipped_model(
    shipped, tmp_path
) -> None:
    out = tmp_path / "model.json"
    result = train_nose(NoseSettings(seed=DEFAULT_SEED), out)
    assert result.model.training["seed"] == DEFAULT_SEED
    again, theirs = json.loads(out.read_text()), to_json(shipped)
    # provenance and metrics; the floats agree to within what another BLAS or
    # scikit-learn release changes in the last digits
    assert_same_tree(again["training"], theirs["training"])
    margin = theirs["comparison"]["log_odds_margin"]
    assert again["comparison"]["log_odds_margin"] == pytest.approx(margin, rel=1e-6)
    assert result.comparison.separated > 0.9 and result.comparison.same_exceed < 0.005
    for section in ("standardise", "logistic", "calibration", "novelty"):
        for key, value in theirs[section].items():
            if key != "method":
                assert np.allclose(again[section][key], value, rtol=1e-6), key
    report = result.report
    assert report.accuracy > 0.9 and report.brier < 0.07
    assert report.calibration_error < 0.03
    scales = [f.stratum for f in report.strata]
    assert scales == list(result.settings.noise_scales) == [1.0, 1.5, 2.0, 2.5, 3.0]
    assert report.strata[0].accuracy > 0.99  # the factory's noise
    assert all(f.unknown < 0.02 for f in report.strata)  # noisy is not novel
    assert result.model.background_mean is not None  # the nothing-to-smell gate
    assert result.model.undecided == UNDECIDED


@pytest.mark.parametrize(
    ("scale", "accuracy", "ece"), [(1.0, 0.99, 0.08), (2.0, 0.92, 0.08), (3.0, 0.8, 0.1)]
)
def test_the_shipped_model_holds_on_held_out_worlds_per_noise_scale(
    shipped, scale, accuracy, ece
) -> None:
    held_out = collect_readings(seed=12345, worlds=20, per_world=20, noise_scale=scale)
    p = shipped.probability(held_out.readings)  # calibrated P(coffee)
    known = shipped.known(held_out.readings)
    assert known.mean() >= 0.98  # a noisier nose is not a novel one
    # the degree is that probability, unknown where novel or undecided
    degree = shipped.degrees(held_out.readings, "coffee")
    decided = known & (np.abs(p - 0.5) >= UNDECIDED)
    assert np.array_equal(np.isnan(degree), ~decided)
    assert np.allclose(degree[decided], p[decided])
    y = held_out.labels[known] == "coffee"
    assert np.mean((p[known] >= 0.5) == y) > accuracy
    bins = reliability(p[known], y, 10)
    assert calibration_error(bins) < ece
    for b in bins:
        if b.count >= 30:
            assert abs(b.predicted - b.observed) < 0.15, b
    if scale == 1.0:
        assert brier(p[known], y) < 0.02
        # where the executor smells (the nose over the cup) it is right
        close = known & (held_out.distances < 0.1)
        assert np.all((p[close] >= 0.5) == (held_out.labels[close] == "coffee"))


def test_held_out_readings_pooled_over_the_noise_scales_are_calibrated(
    shipped,
) -> None:
    parts = [
        collect_readings(seed=54321, worlds=12, per_world=20, noise_scale=k)
        for k in (1.0, 1.5, 2.0, 2.5, 3.0)
    ]
    p = np.concatenate([shipped.probability(d.readings) for d in parts])
    y = np.concatenate([d.labels for d in parts]) == "coffee"
    known = np.concatenate([shipped.known(d.readings) for d in parts])
    assert known.mean() >= 0.98
    assert calibration_error(reliability(p[known], y[known], 10)) < 0.05
    assert brier(p[known], y[known]) < 0.08


def test_clean_air_and_a_strange_smell_are_unknown_not_chocolate(shipped) -> None:
    table = symbol_table(GROUNDING, DESCRIPTIONS)
    with make_world("coffee", seed=2) as world:
        (far,) = world.sense(NoseRequest())  # no cup within reach
        pose = world.pose_belief()
        percept = convert(far, pose, table.vectors)
        assert np.isnan(shipped.degrees(percept.attributes["odour"][None], "coffee"))
        assert truth_of("coffee cup1", percept, table) is None
        x, y, _ = world.true_position(world.coffee_in)
        world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        (near,) = world.sense(NoseRequest())
        assert truth_of("coffee cup1", convert(near, pose, table.vectors), table)
    solvent = np.full((1, len(ATTRIBUTES)), 1.0)
    solvent[0, 1] = 4.0  # the alcohol channel alone, far above any drink
    assert np.isnan(shipped.degrees(solvent, "chocolate")).all()


def test_the_coffee_scenario_grounds_smell_in_the_learned_model() -> None:
    table = symbol_table(GROUNDING, DESCRIPTIONS)
    g = table.grounding.lookup("coffee", "cup")
    assert isinstance(g.membership, anchoring.SmellMembership)
    assert g.membership.label == "coffee"
    assert [(v.name, v.channels, v.normalise) for v in table.vectors] == [
        ("odour", ATTRIBUTES, False)
    ]


@pytest.mark.parametrize("scale", [1.0, 2.0, 3.0])
def test_clean_air_is_unknown_at_every_noise_scale(shipped, scale) -> None:
    air = collect_air(seed=4242, worlds=10, per_world=3, noise_scale=scale)
    assert np.isnan(shipped.degrees(air, "coffee")).all()


def _grounding_with(path: str) -> dict:
    table = copy.deepcopy(GROUNDING)
    for predicate in ("coffee", "chocolate"):
        table["cup"][predicate]["params"]["model"] = path
    return table


def _bad_models(tmp_path):
    corrupt = tmp_path / "corrupt.json"
    corrupt.write_text("{ not json")
    other = tmp_path / "other.json"  # a consistent model of a four-channel nose
    c = 4
    four = anchoring.SmellModel(
        channels=tuple(f"odour_{i}" for i in range(c)),
        classes=("chocolate", "coffee"),
        floor=1e-3,
        mean=np.zeros(c),
        scale=np.ones(c),
        coef=np.ones(c),
        intercept=0.0,
        calibration=(-1.0, 0.0),
        class_means=np.zeros((2, c)),
        class_precisions=np.stack([np.eye(c)] * 2),
        threshold=10.0,
    )
    anchoring.save_smell_model(four, other)
    return [
        (tmp_path / "missing.json", "no such file"),
        (corrupt, "not valid JSON"),
        (other, "trained on channels"),
    ]


def test_a_bad_model_is_a_symbol_table_error_naming_the_file(tmp_path) -> None:
    for path, problem in _bad_models(tmp_path):
        with pytest.raises(SymbolTableError, match=problem) as caught:
            symbol_table(_grounding_with(str(path)), DESCRIPTIONS)
        assert str(path) in str(caught.value)


def test_run_coffee_with_a_bad_model_exits_2_naming_it(
    tmp_path, monkeypatch, capsys
) -> None:
    for path, problem in _bad_models(tmp_path):
        monkeypatch.setattr(coffee_scenario, "GROUNDING", _grounding_with(str(path)))
        assert main(["run", "coffee"]) == 2
        err = capsys.readouterr().err
        assert str(path) in err and problem in err and "Traceback" not in err


def test_experiment_report_with_a_bad_model_exits_2_naming_it(
    tmp_path, monkeypatch, capsys
) -> None:
    missing = tmp_path / "missing.json"
    monkeypatch.setattr(coffee_scenario, "GROUNDING", _grounding_with(str(missing)))
    assert main(["experiment", "report", "--only", "coffee", "--seeds", "1"]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and "no such file" in err


def test_experiment_nose_writes_a_model_the_grounding_reads(tmp_path, capsys) -> None:
    out = tmp_path / "small.json"
    argv = [
        "experiment",
        "nose",
        "--worlds",
        "5",
        "--per-world",
        "6",
        "--out",
        str(out),
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "5-fold cross-validation" in text and "Brier" in text and str(out) in text
    table = symbol_table(_grounding_with(str(out)), DESCRIPTIONS)
    assert "coffee" in table.grounding


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["experiment", "nose", "--worlds", "2", "--noise-scales", "1"],
            "--worlds 2 x 1 --noise-scales give 2 sensor units, fewer than the 5 folds",
        ),
        (
            ["experiment", "nose", "--worlds", "1", "--per-world", "2"],
            "raise --worlds or --per-world",
        ),
        (["experiment", "nose", "--noise-scales", "1", "1"], "distinct --noise-scales"),
        (["experiment", "nose", "--noise-scales", "0"], "argument --noise-scales"),
        (["experiment", "nose", "--out", "/nonexistent/dir/m.json"], "no directory"),
    ],
)
def test_experiment_nose_bad_input_exits_2(argv, message, capsys) -> None:
    assert main(argv) == 2
    assert message in capsys.readouterr().err
