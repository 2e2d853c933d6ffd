import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import anchoring
from anchoring.matching import degree_matrix, match
from anchoring.smell import (
    FORMAT,
    LOG_ODDS_CLIP,
    VERSION,
    SmellMembership,
    SmellModelError,
    from_json,
    load_model,
    log_odds,
    save_model,
    to_json,
)
from anchoring.smell_training import (
    ReliabilityBin,
    TrainingConfig,
    brier,
    calibration_error,
    comparison_margin,
    cross_validate,
    fit,
    reliability,
    train,
)
from anchoring.table import PerceptTable

CHANNELS = ("c0", "c1", "c2")
SHIFT = np.array([0.4, -0.3, 0.2])  # between the class means, in log space


def synthetic(n_groups: int, per_group: int, seed: int):
    """Two classes of log-normal readings, each group with its own offset (drift).

    In log space a class is N(±SHIFT/2 + offset, 0.2² I): the Bayes posterior is a
    logistic function, so a calibrated model can match it.
    """
    rng = np.random.default_rng(seed)
    readings, labels, groups = [], [], []
    for g in range(n_groups):
        offset = rng.normal(0.0, 0.05, 3)
        for k in range(per_group):
            positive = k % 2 == 0
            centre = (SHIFT / 2 if positive else -SHIFT / 2) + offset
            readings.append(np.exp(centre + rng.normal(0.0, 0.2, 3)))
            labels.append("yes" if positive else "no")
            groups.append(g)
    return np.array(readings), np.array(labels), np.array(groups)


@pytest.fixture(scope="module")
def data():
    return synthetic(30, 40, seed=0)


@pytest.fixture(scope="module")
def model(data):
    readings, labels, _ = data
    return fit(readings, labels, CHANNELS, "yes")


def test_the_rebuilt_model_computes_what_scikit_learn_computes(data, model) -> None:
    from sklearn.calibration import CalibratedClassifierCV
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    readings, labels, _ = data
    reference = CalibratedClassifierCV(
        make_pipeline(StandardScaler(), LogisticRegression(C=1.0)),
        method="sigmoid",
        cv=5,
        ensemble=False,
    ).fit(np.log(np.maximum(readings, 1e-3)), labels == "yes")
    probe = np.exp(np.random.default_rng(1).normal(0.0, 0.3, (50, 3)))
    expected = reference.predict_proba(np.log(probe))[:, 1]
    assert np.allclose(model.probability(probe), expected, atol=1e-12)


def test_held_out_probabilities_are_calibrated(model) -> None:
    readings, labels, _ = synthetic(30, 40, seed=99)  # other groups, other noise
    p = model.degrees(readings, "yes")
    known = ~np.isnan(p)
    assert known.mean() > 0.99
    y = labels[known] == "yes"
    bins = reliability(p[known], y, 5)
    for b in bins:
        if b.count >= 40:  # enough readings for a frequency to mean something
            assert abs(b.predicted - b.observed) < 0.1, b
    assert calibration_error(bins) < 0.05
    # the model is not overconfident: its Brier score is near the Bayes one
    bayes = 1.0 / (1.0 + np.exp(-(np.log(readings) @ SHIFT / 0.04)))
    assert brier(p[known], y) < brier(bayes[known], y) + 0.01


def test_degrees_of_the_two_classes_sum_to_one(data, model) -> None:
    readings, _, _ = data
    yes, no = model.degrees(readings, "yes"), model.degrees(readings, "no")
    both = ~np.isnan(yes)
    assert np.allclose(yes[both] + no[both], 1.0)
    assert np.array_equal(np.isnan(yes), np.isnan(no))


def test_a_reading_unlike_any_training_reading_is_unknown(data, model) -> None:
    readings, _, _ = data
    assert model.known(readings).all()  # the threshold is above every training D²
    novel = np.array([[5.0, 0.05, 1.0], [1e-4, 1e-4, 1e-4], [1.0, 1.0, 40.0]])
    assert not model.known(novel).any()
    assert np.isnan(model.degrees(novel, "yes")).all()
    # ... while the classifier alone would have answered confidently
    p = model.probability(novel)
    assert np.all((p < 0.1) | (p > 0.9))


def test_an_unknown_degree_is_an_unobserved_predicate_in_matching(model) -> None:
    grounding = anchoring.Grounding()
    membership = SmellMembership(model, "yes")
    grounding.register("sweet", anchoring.PredicateGrounding("odour", membership))
    description = anchoring.describe({"sweet"})
    typical = np.exp(SHIFT / 2)
    novel = np.array([5.0, 0.05, 1.0])
    seen = match(description, {"odour": typical}, grounding)
    assert seen.complete and seen.degrees["sweet"] > 0.5
    unknown = match(description, {"odour": novel}, grounding)
    assert unknown.unobserved == {"sweet"}
    assert (unknown.necessity, unknown.possibility) == (0.0, 1.0)
    percepts = [
        anchoring.Percept(f"p{i}", "nose", 0.0, {"odour": v})
        for i, v in enumerate((typical, novel))
    ]
    matrix = degree_matrix(
        [description], PerceptTable.from_percepts(percepts), grounding
    )
    assert matrix.complete.tolist() == [[True, False]]
    assert matrix.possibility[0, 0] == pytest.approx(seen.possibility)
    assert matrix.possibility[0, 1] == 1.0 and matrix.necessity[0, 1] == 0.0


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.0, 100.0), min_size=3, max_size=3))
def test_degrees_are_in_the_unit_interval_or_unknown(model, reading) -> None:
    (degree,) = model.degrees(np.array([reading]), "yes")
    assert math.isnan(degree) or 0.0 <= degree <= 1.0


def test_the_membership_checks_its_class_and_width(model) -> None:
    with pytest.raises(ValueError, match="not 'maybe'"):
        SmellMembership(model, "maybe")
    grounding = anchoring.PredicateGrounding("odour", SmellMembership(model, "no"))
    with pytest.raises(ValueError, match="size 3"):
        grounding.degrees(np.ones((1, 4)))


def test_training_is_deterministic_and_reports_grouped_cross_validation() -> None:
    readings, labels, groups = synthetic(10, 30, seed=2)
    a, report = train(readings, labels, groups, CHANNELS, "yes", provenance={"s": 1})
    b, again = train(readings, labels, groups, CHANNELS, "yes", provenance={"s": 1})
    assert to_json(a) == to_json(b) and report == again
    assert report.readings == 300 and report.groups == 10 and report.folds == 5
    assert 0.8 < report.accuracy <= 1.0 and report.brier < 0.15
    assert sum(b.count for b in report.reliability) <= report.readings
    assert a.training["report"]["accuracy"] == report.accuracy
    assert a.training["s"] == 1


def test_cross_validation_needs_enough_groups(data) -> None:
    readings, labels, _ = data
    with pytest.raises(ValueError, match="at least 5 groups"):
        cross_validate(readings, labels, np.zeros(len(labels)), CHANNELS, "yes")
    with pytest.raises(ValueError, match="two classes"):
        fit(readings, np.full(len(labels), "yes"), CHANNELS, "yes")
    with pytest.raises(ValueError, match="novelty_margin"):
        TrainingConfig(novelty_margin=0.5)


def test_reliability_bins_and_calibration_error() -> None:
    bins = reliability(np.array([0.05, 0.1, 0.95, 1.0]), np.array([0, 0, 1, 0]), 2)
    assert [b.count for b in bins] == [2, 2]
    assert bins[1].observed == 0.5 and bins[1].predicted == pytest.approx(0.975)
    assert calibration_error([ReliabilityBin(0, 1, 0, math.nan, math.nan)]) != 0.0


def test_a_model_file_round_trips(tmp_path, model) -> None:
    path = tmp_path / "model.json"
    save_model(model, path)
    again = load_model(path, CHANNELS)
    assert to_json(again) == to_json(model)
    probe = np.exp(np.random.default_rng(3).normal(0.0, 0.3, (20, 3)))
    assert np.array_equal(
        again.degrees(probe, "yes"), model.degrees(probe, "yes"), equal_nan=True
    )
    data = json.loads(path.read_text())
    assert data["format"] == FORMAT and data["version"] == VERSION
    assert data["features"]["channels"] == list(CHANNELS)


def _corrupt(data: dict, change) -> dict:
    data = json.loads(json.dumps(data))
    change(data)
    return data


@pytest.mark.parametrize(
    ("change", "problem"),
    [
        (lambda d: d.update(format="something else"), "not a smell model"),
        (lambda d: d.update(version=99), "format version 99"),
        (lambda d: d["logistic"].pop("coef"), "missing key 'logistic.coef'"),
        (lambda d: d["logistic"].update(coef=[1.0]), "coef must have shape"),
        (lambda d: d["standardise"].update(scale=[0.0, 1.0, 1.0]), "must be > 0"),
        (lambda d: d["calibration"].update(method="isotonic"), "sigmoid"),
        (lambda d: d["novelty"].update(threshold="x"), "bad parameters"),
    ],
)
def test_a_bad_model_file_is_named_with_its_problem(tmp_path, model, change, problem):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_corrupt(to_json(model), change)))
    with pytest.raises(SmellModelError, match=problem) as caught:
        load_model(path)
    assert str(path) in str(caught.value)


def test_missing_corrupt_and_incompatible_files_are_errors(tmp_path, model) -> None:
    with pytest.raises(SmellModelError, match="no such file") as caught:
        load_model(tmp_path / "absent.json")
    assert "absent.json" in str(caught.value)
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": ')
    with pytest.raises(SmellModelError, match="not valid JSON"):
        load_model(broken)
    good = tmp_path / "good.json"
    save_model(model, good)
    with pytest.raises(SmellModelError, match="trained on channels") as caught:
        load_model(good, ("c0", "c1", "c2", "c3"))
    assert "good.json" in str(caught.value)
    with pytest.raises(SmellModelError, match="not a smell model"):
        from_json([1, 2, 3])
    assert isinstance(caught.value, ValueError)


def _air(n: int, seed: int) -> np.ndarray:
    """Tight readings at the edge of both classes' spread: 'clean air'."""
    centre = np.array([0.0, 0.0, -0.8])  # in log space; within the D² threshold
    return np.exp(centre + np.random.default_rng(seed).normal(0.0, 0.03, (n, 3)))


def test_readings_nearer_clean_air_than_either_class_are_unknown(data) -> None:
    readings, labels, _ = data
    plain = fit(readings, labels, CHANNELS, "yes")
    gated = fit(readings, labels, CHANNELS, "yes", background=_air(200, 1))
    probe = _air(50, 2)
    assert plain.known(probe).mean() > 0.8  # within the D² threshold: admitted
    assert not gated.known(probe).any()  # nearer clean air than either class
    assert np.isnan(gated.degrees(probe, "yes")).all()
    # the readings of the classes stay known, with the same probabilities
    assert gated.known(readings).mean() > 0.99
    assert np.allclose(gated.probability(readings), plain.probability(readings))


def test_a_model_with_a_background_round_trips(tmp_path, data) -> None:
    readings, labels, _ = data
    gated = fit(readings, labels, CHANNELS, "yes", background=_air(200, 1))
    path = tmp_path / "gated.json"
    save_model(gated, path)
    again = load_model(path, CHANNELS)
    assert to_json(again) == to_json(gated)
    assert "background_mean" in json.loads(path.read_text())["novelty"]
    probe = np.vstack([readings[:20], _air(5, 3)])
    assert np.array_equal(
        again.degrees(probe, "yes"), gated.degrees(probe, "yes"), equal_nan=True
    )


def test_a_background_needs_both_parameters_and_two_readings(data, model) -> None:
    readings, labels, _ = data
    with pytest.raises(ValueError, match="go together"):
        anchoring.SmellModel(
            **{
                k: getattr(model, k)
                for k in (
                    "channels classes floor mean scale coef intercept calibration "
                    "class_means class_precisions threshold"
                ).split()
            },
            background_mean=np.zeros(3),
        )
    with pytest.raises(ValueError, match="background readings"):
        fit(readings, labels, CHANNELS, "yes", background=_air(1, 1))


def test_a_degree_near_one_half_is_undecided_and_round_trips(tmp_path, data) -> None:
    readings, labels, _ = data
    plain = fit(readings, labels, CHANNELS, "yes")
    banded = fit(readings, labels, CHANNELS, "yes", TrainingConfig(undecided=0.2))
    p = plain.probability(readings)
    yes = banded.degrees(readings, "yes")
    near = np.abs(p - 0.5) < 0.2
    assert near.any() and (~near).any()
    assert np.isnan(yes[near]).all() and np.allclose(yes[~near], p[~near])
    assert np.array_equal(np.isnan(banded.degrees(readings, "no")), near)
    path = tmp_path / "banded.json"
    save_model(banded, path)
    assert load_model(path, CHANNELS).undecided == 0.2
    with pytest.raises(ValueError, match="undecided"):
        TrainingConfig(undecided=0.5)


def test_evidence_keeps_undecided_degrees_and_drops_gated_readings(data) -> None:
    readings, labels, _ = data
    model = fit(
        readings,
        labels,
        CHANNELS,
        "yes",
        TrainingConfig(undecided=0.2),
        background=_air(200, 1),
    )
    p = model.probability(readings)
    evidence = model.evidence(readings, "yes")
    near = np.abs(p - 0.5) < 0.2
    assert near.any()
    assert np.allclose(evidence[near], p[near])  # undecided, but still measured
    assert np.isnan(model.degrees(readings, "yes")[near]).all()
    air = _air(20, 2)
    assert model.clean_air(air).all() and not model.clean_air(readings).mean() > 0.01
    assert np.isnan(model.evidence(air, "yes")).all()  # clean air is no evidence
    membership = SmellMembership(model, "no")
    assert np.allclose(membership.evidence(readings), 1.0 - p)
    assert membership.undecided == 0.2 and membership.margin is None


def test_a_comparison_margin_round_trips_and_is_checked(tmp_path, model) -> None:
    data = to_json(model)
    data["comparison"] = {"log_odds_margin": 4.5}
    path = tmp_path / "margin.json"
    path.write_text(json.dumps(data))
    again = load_model(path, CHANNELS)
    assert again.comparison_margin == 4.5
    assert to_json(again)["comparison"] == {"log_odds_margin": 4.5}
    assert "comparison" not in to_json(model)
    data["comparison"] = {"log_odds_margin": -1.0}
    path.write_text(json.dumps(data))
    with pytest.raises(SmellModelError, match="comparison_margin"):
        load_model(path)
    data["comparison"] = {"margin": 0.4}  # a margin of probabilities: not read
    path.write_text(json.dumps(data))
    with pytest.raises(SmellModelError, match="log_odds_margin"):
        load_model(path)


def test_log_odds_are_clipped_and_odd() -> None:
    p = np.array([0.0, 1e-6, 0.13, 0.5, 0.87, 1.0, np.nan])
    t = log_odds(p)
    floor = np.log(LOG_ODDS_CLIP / (1 - LOG_ODDS_CLIP))
    assert t[0] == t[1] == pytest.approx(floor) and t[5] == pytest.approx(-floor)
    assert t[2] == pytest.approx(-t[4]) and t[3] == 0.0 and np.isnan(t[6])
    assert np.all(np.diff(t[:6]) >= 0.0)


def test_the_comparison_margin_separates_same_from_different_odours() -> None:
    rng = np.random.default_rng(0)
    degrees, labels, groups = [], [], []
    for unit in range(40):
        bias = rng.normal(0.0, 0.15)  # one unit's bias, common to both odours
        for k in range(24):
            positive = (k // 3) % 2 == 0  # placements of 3 readings, alternating
            centre = (0.8 if positive else 0.2) + bias
            degrees.append(float(np.clip(centre + rng.normal(0.0, 0.05), 0, 1)))
            labels.append("yes" if positive else "no")
            groups.append(unit)
    figures = comparison_margin(
        np.array(degrees), np.array(labels), np.array(groups), "yes", 3, 0.995
    )
    assert 0.0 < figures.margin < 0.3
    assert figures.same_exceed <= 0.005 + 1e-9
    assert figures.separated > 0.99 and figures.reversed == 0.0
    with pytest.raises(ValueError, match="no two means"):
        comparison_margin(np.array([0.5]), np.array(["yes"]), np.zeros(1), "yes")
