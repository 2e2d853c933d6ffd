"""The sweep's conditions: issue 13's presets, or the product of the values given."""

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


def test_the_presets_are_the_issues_list_in_order() -> None:
    assert [c.label for c in PRESETS] == [
        "default",
        "noise ×2",
        "noise ×3",
        "miss 0.1",
        "miss 0.3",
        "failure 0.2",
        "false positives 1",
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
    assert [c.knobs() for c in grid] == [
        {"noise_scale": n, "miss": 0.0, "detection_failure": 0.0, "false_positives": f}
        for n in (1.0, 2.0)
        for f in (0.5, 1.0)
    ]
    assert grid[0].flags() == "--false-positives 0.5"


@pytest.mark.parametrize(
    "knobs",
    [{"miss": -0.1}, {"noise_scale": float("nan")}, {"false_positives": float("inf")}],
)
def test_a_negative_or_non_finite_value_is_refused(knobs: dict) -> None:
    with pytest.raises(ValueError, match=next(iter(knobs))):
        Condition(**knobs)


def test_an_unknown_knob_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown knobs"):
        product({"confusion": [0.1]})
