import math

import pytest

import anchoring
from executor.symbols import (
    SymbolTableError,
    convert_descriptions,
    convert_grounding,
    symbol_table,
)
from tests.executor import cases


def test_shared_descriptions_are_indefinite_unique_ones_definite() -> None:
    descriptions, types = convert_descriptions(cases.DESCRIPTIONS)
    assert not descriptions["p"].definite and not descriptions["q"].definite
    assert descriptions["big"].definite and descriptions["the-sweet-box"].definite
    assert types["p"] == "box" and descriptions["p"].object_type == "box"


@pytest.mark.parametrize(
    ("predicate", "attributes", "expected"),
    [
        ("small", {"size": 0.3}, 1.0),
        ("small", {"size": 0.6}, 0.5),
        ("red", {"hue": 355.0}, 1.0),  # hue wraps at 360°
        ("tagged", {"label": 1.0}, 1.0),
        ("tagged", {"label": 0.0}, 0.0),
        ("sweet", {"odour": (1.0, 0.0, 0.0, 0.0)}, 1.0),
    ],
)
def test_memberships_convert(predicate, attributes, expected) -> None:
    grounding, _ = convert_grounding(cases.GROUNDING)
    g = grounding.lookup(predicate, "box")
    value = attributes[g.attribute]
    assert g.degree(value) == pytest.approx(expected)


def test_prototype_matches_the_scaled_reading_as_the_world_says() -> None:
    # exp(-|z |p|/|z| - p|² / 2 sd²) with z = 3 * (1, 1, 0, 0), p = (2, 0, 0, 0)
    table = {
        "t": {
            "x": {
                "attribute": "odour",
                "membership": "prototype",
                "params": {
                    "prototype": (2.0, 0.0, 0.0, 0.0),
                    "sd": 0.5,
                    "channels": ("a", "b", "c", "d"),
                },
            }
        }
    }
    grounding, vectors = convert_grounding(table)
    z = [3.0, 3.0, 0.0, 0.0]
    scaled = [v * 2.0 / math.hypot(*z) for v in z]
    expected = math.exp(-((scaled[0] - 2.0) ** 2 + scaled[1] ** 2) / (2 * 0.25))
    unit = [v / math.hypot(*z) for v in z]
    assert grounding.lookup("x", "t").degree(unit) == pytest.approx(expected)
    assert vectors[0].channels == ("a", "b", "c", "d") and vectors[0].normalise


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (
            {"attribute": "size", "membership": "bell", "params": ()},
            "unknown membership",
        ),
        (
            {"attribute": "size", "membership": "trapezoid", "params": (1, 2)},
            "4 numeric",
        ),
        ({"membership": "trapezoid", "params": (0, 1, 2, 3)}, "names no attribute"),
        ({"attribute": "size", "membership": "trapezoid", "params": (3, 2, 1, 0)}, "x"),
        (
            {"attribute": "o", "membership": "prototype", "params": {"sd": 1}},
            "prototype",
        ),
    ],
)
def test_bad_grounding_entries_are_named(entry, message) -> None:
    with pytest.raises(
        SymbolTableError, match="predicate 'x'" if message == "x" else message
    ):
        convert_grounding({"t": {"x": entry}})


@pytest.mark.parametrize(
    ("descriptions", "message"),
    [
        ({"a": {"predicates": frozenset({"small"})}}, "no type"),
        ({"a": {"type": "box", "predicates": "small"}}, "set of names"),
        ({"a": {"type": "box", "predicates": frozenset({"shiny"})}}, "shiny"),
    ],
)
def test_bad_descriptions_are_named(descriptions, message) -> None:
    with pytest.raises(SymbolTableError, match=message):
        symbol_table(cases.GROUNDING, descriptions)


def test_an_object_with_no_description_is_an_error_naming_it() -> None:
    table = symbol_table(
        cases.GROUNDING, {"t": {"type": "box", "predicates": frozenset()}}
    )
    assert table.types["t"] == "box"
    with pytest.raises(SymbolTableError, match="'t' has no symbolic description"):
        table.description("t")


def test_with_symbol_needs_a_type() -> None:
    with pytest.raises(SymbolTableError, match="object type"):
        cases.table().with_symbol("k", anchoring.the("small"))
