import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.membership_batch import evaluate_plan, plan_evaluation
from anchoring.percept import Percept
from anchoring.predicates import (
    Categorical,
    Gaussian,
    PredicateGrounding,
    Trapezoid,
    Triangle,
)
from anchoring.table import PerceptTable


class Ramp:
    """A membership of no known family: evaluated on its own, through degrees."""

    kind = "numeric"

    def __call__(self, values: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(values, float), 0.0, 1.0)


def reference(keys, table):
    """Each key evaluated alone with PredicateGrounding.degrees: the scalar path."""
    degrees = np.ones((len(keys), len(table)))
    observed = np.zeros((len(keys), len(table)), dtype=bool)
    for k, (_, g) in enumerate(keys):
        column = table.column(g.attribute)
        if column is None:
            continue
        observed[k] = column.observed
        degrees[k, column.observed] = g.degrees(column.values[column.observed])
    return degrees, observed


@st.composite
def corners(draw, low=-1.0, high=2.0):
    values = sorted(draw(st.lists(st.floats(low, high), min_size=4, max_size=4)))
    if draw(st.booleans()):  # a vertical edge (a == b or c == d)
        i = draw(st.sampled_from([0, 2]))
        values[i + 1] = values[i]
    return values


@st.composite
def numeric_grounding(draw):
    a, b, c, d = draw(corners())
    kind = draw(st.sampled_from(["trapezoid", "periodic", "triangle", "g1", "g3"]))
    if kind in ("trapezoid", "periodic", "triangle") and not a < d:
        return PredicateGrounding("hsv", Trapezoid(a, b, c, d), 0)
    if kind == "trapezoid":
        return PredicateGrounding("hsv", Trapezoid(a, b, c, d), 0)
    if kind == "periodic" and a < d:
        return PredicateGrounding("hsv", Trapezoid(a, b, c, d, period=4.0), 1)
    if kind == "triangle" and a < d:
        return PredicateGrounding("size", Triangle(a, (a + d) / 2, d))
    if kind == "g1":
        return PredicateGrounding("size", Gaussian(b, draw(st.floats(0.05, 2.0))))
    mean = tuple(draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3)))
    return PredicateGrounding("odour", Gaussian(mean, draw(st.floats(0.05, 2.0))))


LABELS = ("cup", "box", "can")


@st.composite
def percepts(draw):
    count = draw(st.integers(1, 7))
    result = []
    for i in range(count):
        attributes: dict[str, object] = {}
        if draw(st.booleans()):
            attributes["hsv"] = np.array(
                draw(st.lists(st.floats(-3, 3), min_size=3, max_size=3))
            )
        if draw(st.booleans()):
            attributes["size"] = draw(st.floats(-1.5, 2.5))
        if draw(st.booleans()):
            attributes["odour"] = np.array(
                draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3))
            )
        if draw(st.booleans()) or not attributes:
            attributes["shape"] = draw(st.sampled_from(LABELS))
        result.append(Percept(f"p{i}", "camera", 0.0, attributes))
    return result


@settings(max_examples=150, deadline=None)
@given(
    groundings=st.lists(numeric_grounding(), min_size=1, max_size=8),
    labels=st.lists(st.sampled_from(LABELS), max_size=3),
    ramp=st.booleans(),
    seen=percepts(),
)
def test_grouped_evaluation_equals_each_key_alone(groundings, labels, ramp, seen):
    keys = [(f"n{k}", g) for k, g in enumerate(groundings)]
    keys += [
        (f"l{k}", PredicateGrounding("shape", Categorical({label: 0.7}, 0.1)))
        for k, label in enumerate(labels)
    ]
    if ramp:
        keys.append(("ramp", PredicateGrounding("size", Ramp())))
    table = PerceptTable.from_percepts(seen)
    degrees, observed = evaluate_plan(plan_evaluation(keys), table)
    expected_degrees, expected_observed = reference(keys, table)
    np.testing.assert_array_equal(observed, expected_observed)
    np.testing.assert_array_equal(degrees, expected_degrees)  # bit for bit
    assert np.all((degrees >= 0.0) & (degrees <= 1.0))


def test_keys_are_grouped_by_attribute_and_family():
    small = PredicateGrounding("size", Trapezoid(0, 0, 0.1, 0.2))
    large = PredicateGrounding("size", Trapezoid(0.1, 0.2, 1, 2))
    hue = PredicateGrounding("hsv", Trapezoid(0.9, 0.95, 1.05, 1.1, period=1.0), 0)
    odour = PredicateGrounding("odour", Gaussian((1.0, 0.0), 0.3))
    plan = plan_evaluation([("small", small), ("hue", hue), ("large", large)])
    assert [g.keys for g in plan.groups] == [(0, 2), (1,)]
    plan = plan_evaluation(
        [("odour", odour), ("ramp", PredicateGrounding("x", Ramp()))]
    )
    assert [g.family for g in plan.groups] == ["gaussian", "single"]


def test_a_wrong_kind_names_the_first_key_that_reads_it():
    table = PerceptTable.from_percepts([Percept("p", "camera", 0.0, {"shape": "cup"})])
    keys = [
        ("cup", PredicateGrounding("shape", Categorical({"cup": 1.0}))),
        ("wide", PredicateGrounding("shape", Trapezoid(0, 1, 2, 3))),
    ]
    with pytest.raises(ValueError, match="predicate 'wide' cannot read label"):
        evaluate_plan(plan_evaluation(keys), table)


def test_a_wrong_shape_is_reported_once_per_group():
    table = PerceptTable.from_percepts(
        [Percept("p", "camera", 0.0, {"odour": np.array([1.0, 0.0])})]
    )
    keys = [("coffee", PredicateGrounding("odour", Gaussian((1.0, 0.0, 0.0), 0.3)))]
    with pytest.raises(ValueError, match="prototype needs vectors of size 3"):
        evaluate_plan(plan_evaluation(keys), table)
