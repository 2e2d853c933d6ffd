"""The sweep's conditions: the presets, or the product of the values given."""

import pytest

from executor.experiments.robustness.conditions import (
    KNOBS,
    PRESETS,
    Condition,
    product,
)
from executor.scenario import FAULT_OPTIONS


def test_the_knobs_are_the_runs_fault_options() -> None:
    assert KNOBS == FAULT_OPTIONS


def test_the_presets_are_each_knobs_sweep_values_then_the_combinations() -> None:
    assert [c.label for c in PRESETS] == [
        "default",
        "noise ×2",
        "noise ×3",
        "noise ×4",
        "miss 0.1",
        "miss 0.3",
        "failure 0.2",
        "false positives 1",
        "disturb swap",
        "disturb move",
        "disturb remove",
        "noise ×2 + miss 0.3",
        "noise ×2 + miss 0.3 + failure 0.2",
        "noise ×3 + miss 0.3 + failure 0.2 + false positives 1",
    ]
    assert PRESETS[0] == Condition() and PRESETS[0].options() == {}


def test_no_value_given_is_the_presets() -> None:
    assert product({}) == PRESETS
    assert product(dict.fromkeys(KNOBS)) == PRESETS


def test_values_given_make_their_product_the_others_at_default() -> None:
    grid = product({"noise_scale": [1.0, 2.0], "false_positives": [0.5, 1.0, 1.0]})
    assert [c.options() for c in grid] == [
        {"false_positives": 0.5},
        {"false_positives": 1.0},
        {"noise_scale": 2.0, "false_positives": 0.5},
        {"noise_scale": 2.0, "false_positives": 1.0},
    ]
    assert grid[0].flags() == "--false-positives 0.5"
    assert set(grid[0].knobs()) == set(KNOBS)


def test_a_disturbance_is_a_word_and_its_rate_a_number() -> None:
    grid = product({"disturb": ["swap", "move"], "disturb_rate": [2.0]})
    assert [c.label for c in grid] == [
        "disturb swap + rate 2",
        "disturb move + rate 2",
    ]
    assert grid[0].flags() == "--disturb swap --disturb-rate 2"
    with pytest.raises(ValueError, match="disturb_rate .--disturb-rate. needs disturb"):
        product({"disturb_rate": [2.0]})


@pytest.mark.parametrize(
    "knobs",
    [{"miss": -0.1}, {"noise_scale": float("nan")}, {"false_positives": float("inf")}],
)
def test_a_negative_or_non_finite_value_is_refused(knobs: dict) -> None:
    with pytest.raises(ValueError, match=next(iter(knobs))):
        Condition(**knobs)


def test_an_unknown_knob_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown knobs"):
        product({"blur": [0.1]})


def test_a_condition_survives_pickling() -> None:
    import pickle

    condition = Condition(miss=0.3, disturb="move")
    assert pickle.loads(pickle.dumps(condition)) == condition
