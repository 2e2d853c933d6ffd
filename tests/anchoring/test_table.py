import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.percept import InvalidPerceptError, Percept
from anchoring.table import PerceptTable


@st.composite
def percepts(draw):
    count = draw(st.integers(1, 8))
    out = []
    for i in range(count):
        attributes: dict[str, object] = {"shape": draw(st.sampled_from(["cup", "box"]))}
        covariances = {}
        if draw(st.booleans()):
            attributes["position"] = np.array(
                draw(st.lists(st.floats(-5, 5), min_size=3, max_size=3))
            )
            if draw(st.booleans()):
                covariances["position"] = np.eye(3) * draw(st.floats(1e-6, 1.0))
        if draw(st.booleans()):
            attributes["weight"] = draw(st.floats(0, 10))
        if draw(st.booleans()):
            attributes["label"] = draw(st.sampled_from(["white", "red"]))
        out.append(Percept(f"p{i}", "camera", 0.0, attributes, covariances))
    return out


@settings(max_examples=80, deadline=None)
@given(seen=percepts(), std=st.floats(0.01, 1.0))
def test_columns_hold_each_percepts_values(seen, std):
    table = PerceptTable.from_percepts(seen, default_position_std=std)
    assert table.ids == tuple(p.id for p in seen)
    for name, column in table.columns.items():
        for row, p in enumerate(seen):
            assert column.observed[row] == (name in p.attributes)
            if name not in p.attributes:
                continue
            value = p.attributes[name]
            if column.kind == "label":
                assert column.levels[column.codes[row]] == value == column.values[row]
            else:
                np.testing.assert_array_equal(column.values[row], value)
    for row, p in enumerate(seen):
        position = p.position()
        assert table.has_position[row] == (position is not None)
        if position is not None:
            np.testing.assert_array_equal(table.positions[row], position)
            expected = p.covariances.get("position", np.eye(3) * std**2)
            np.testing.assert_array_equal(table.position_cov[row], expected)


def with_attribute(pid, value):
    return Percept(pid, "camera", 0.0, {"a": value, "shape": "cup"})


@pytest.mark.parametrize(
    ("values", "message"),
    [
        (["cup", 1.0], "mixes labels and numbers"),
        ([1.0, "cup"], "mixes labels and numbers"),
        ([np.ones(2), "cup"], "mixes labels and numbers"),
        ([1.0, np.ones(2)], "mixes numbers and vectors"),
        ([np.ones(2), 1.0], r"has vectors of sizes \[1, 2\]"),
        ([np.ones(2), np.ones(3)], r"has vectors of sizes \[2, 3\]"),
    ],
)
def test_an_attribute_of_several_kinds_is_named(values, message):
    seen = [with_attribute(f"p{i}", v) for i, v in enumerate(values)]
    with pytest.raises(InvalidPerceptError, match=message):
        PerceptTable.from_percepts(seen)


def test_bad_positions_are_named():
    flat = Percept("flat", "camera", 0.0, {"position": 1.0})
    fine = Percept("fine", "camera", 0.0, {"position": np.zeros(3)})
    with pytest.raises(InvalidPerceptError, match="percept flat: 'position' must be"):
        PerceptTable.from_percepts([fine, flat])
    plane = Percept("plane", "camera", 0.0, {"position": np.zeros(2)})
    with pytest.raises(InvalidPerceptError, match=r"mixed dimensions \[2, 3\]"):
        PerceptTable.from_percepts([fine, plane])
    line = Percept("line", "camera", 0.0, {"position": np.zeros(4)})
    with pytest.raises(InvalidPerceptError, match="2D or 3D, got 4D"):
        PerceptTable.from_percepts([line])
