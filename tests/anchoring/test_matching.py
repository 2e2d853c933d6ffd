import numpy as np
import pytest
from anchoring_cases import CHOCOLATE, COFFEE, cup, scene_grounding, suitcase
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.description import a, the
from anchoring.matching import (
    MatchResult,
    cached_index,
    combine,
    degree_matrix,
    evaluate,
    index_descriptions,
    match,
    matches_from_compiled,
    signature_similarity,
    tnorm,
)
from anchoring.percept import Percept
from anchoring.predicates import (
    Grounding,
    PredicateGrounding,
    Trapezoid,
    UnknownPredicateError,
)
from anchoring.table import PerceptTable

G = scene_grounding()


def test_complete_match_is_a_point_interval():
    p = suitcase("p", [1, 0, 0], 0.3, [0.0, 0.0, 0.1])
    result = match(the("suitcase", "small", "black"), p.attributes, G)
    assert result.complete
    assert result.necessity == result.possibility == 1.0
    assert result.degrees == {"suitcase": 1.0, "small": 1.0, "black": 1.0}


def test_unobserved_predicate_is_unknown_not_false():
    # The smell of a cup is only sensed from near: seen from afar it is unknown.
    p = cup("p", [1, 0, 0])
    result = match(the("cup", "coffee"), p.attributes, G)
    assert result.unobserved == {"coffee"}
    assert result.possibility == 1.0
    assert result.necessity == 0.0
    assert "coffee" not in result.degrees


def test_observed_false_predicate_is_false():
    p = cup("p", [1, 0, 0], odour=CHOCOLATE)
    result = match(the("cup", "coffee"), p.attributes, G)
    assert result.complete and result.possibility < 0.01


@pytest.mark.parametrize(("name", "expected"), [("min", 0.5), ("product", 0.25)])
def test_tnorm_is_selectable(name, expected):
    p = suitcase("p", [0, 0, 0], 0.5, [0.0, 0.0, 0.1])  # half small
    result = match(the("suitcase", "small", "large"), p.attributes, G, name)
    assert result.possibility == pytest.approx(expected)


def test_unknown_tnorm_and_predicate_are_named():
    with pytest.raises(ValueError, match="unknown t-norm 'max'"):
        tnorm("max")
    with pytest.raises(UnknownPredicateError, match="'heavy'"):
        match(the("cup", "heavy"), cup("p", [0, 0, 0]).attributes, G)


def test_wrong_attribute_kind_is_an_error():
    with pytest.raises(ValueError, match="needs a label"):
        match(the("cup"), {"shape": 1.0}, G)


def test_match_result_checks_fire():
    with pytest.raises(ValueError, match="necessity <= possibility"):
        MatchResult(0.9, 0.5, {}, frozenset())
    with pytest.raises(ValueError, match="both observed and unobserved"):
        MatchResult(0.0, 1.0, {"cup": 1.0}, frozenset({"cup"}))


def test_combine_of_nothing_is_one():
    assert combine([]) == 1.0


def random_percepts(rng, n):
    shapes = ["cup", "suitcase", "car"]
    out = []
    for i in range(n):
        attributes = {"shape": shapes[rng.integers(3)]}
        if rng.random() < 0.7:
            attributes["hsv"] = rng.random(3)
        if rng.random() < 0.7:
            attributes["size"] = rng.random(3)
        if rng.random() < 0.5:
            attributes["odour"] = rng.random(3)
        out.append(
            Percept(f"p{i}", "camera", 0.0, {"position": rng.random(3), **attributes})
        )
    return out


DESCRIPTIONS = [
    the("cup", "coffee"),
    the("small", "large", "black", "green"),
    a("suitcase", "small", "black"),
    the("car", "red"),
    the("red", object_type="wine"),
    the("suitcase", "large", "green"),
]


@pytest.mark.parametrize("name", ["min", "product"])
@pytest.mark.parametrize("seed", range(3))
def test_degree_matrix_agrees_with_match(name, seed):
    rng = np.random.default_rng(seed)
    percepts = random_percepts(rng, 12)
    table = PerceptTable.from_percepts(percepts)
    matrix = degree_matrix(DESCRIPTIONS + DESCRIPTIONS[:2], table, G, name)
    for i, description in enumerate(DESCRIPTIONS + DESCRIPTIONS[:2]):
        for j, p in enumerate(percepts):
            expected = match(description, p.attributes, G, name)
            # exactly equal: the grouped pass computes each edge as np.interp does
            assert matrix.possibility[i, j] == expected.possibility
            assert matrix.necessity[i, j] == expected.necessity
            assert matrix.complete[i, j] == expected.complete


def test_index_is_resolved_once_and_shares_identical_descriptions():
    index = index_descriptions([the("cup"), the("cup"), a("cup")], G)
    assert index.inverse.tolist() == [0, 0, 1]
    assert len(index) == 3 and len(index.keys) == 1


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), name=st.sampled_from(["min", "product"]))
def test_degrees_stay_in_unit_interval_and_necessity_below_possibility(seed, name):
    rng = np.random.default_rng(seed)
    table = PerceptTable.from_percepts(random_percepts(rng, 5))
    m = degree_matrix(DESCRIPTIONS, table, G, name)
    assert np.all((0 <= m.necessity) & (m.necessity <= m.possibility))
    assert np.all(m.possibility <= 1)


@settings(max_examples=60, deadline=None)
@given(
    size=st.floats(0.0, 0.4),
    value=st.floats(0.0, 0.15),
    noise=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
)
def test_a_perfect_percept_scores_at_least_as_high_as_a_perturbed_one(
    size, value, noise
):
    description = the("suitcase", "small", "black", "coffee")
    perfect = suitcase("p", [0, 0, 0], size, [0.0, 0.0, value], odour=COFFEE)
    perturbed = suitcase(
        "q",
        [0, 0, 0],
        max(0.0, size + noise[0]),
        [0.0, 0.0, float(np.clip(value + noise[1], 0, 1))],
        odour=np.array(COFFEE) + noise[2],
    )
    best = match(description, perfect.attributes, G)
    other = match(description, perturbed.attributes, G)
    assert best.possibility == 1.0
    assert best.possibility >= other.possibility
    assert best.necessity >= other.necessity


def test_signature_similarity_compares_remembered_attributes():
    remembered = {"hsv": np.array([0.3, 0.5, 0.5]), "shape": "cup"}
    same = {"hsv": np.array([0.3, 0.5, 0.5]), "shape": "cup"}
    other = {"hsv": np.array([0.6, 0.5, 0.5]), "shape": "cup"}
    tol = {"hsv": 0.1, "shape": 1.0, "absent": 1.0}
    assert signature_similarity(remembered, same, tol) == 1.0
    assert signature_similarity(remembered, other, tol) < 0.05
    with pytest.raises(ValueError, match="tolerance"):
        signature_similarity(remembered, same, {"hsv": 0.0})


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), name=st.sampled_from(["min", "product"]))
def test_batched_matches_equal_match_on_the_merged_signature(seed, name):
    rng = np.random.default_rng(seed)
    remembered = random_percepts(rng, len(DESCRIPTIONS))
    seen = random_percepts(rng, len(DESCRIPTIONS))
    cols = rng.permutation(len(seen)).tolist()
    index = index_descriptions(DESCRIPTIONS, G)
    compiled = evaluate(index, PerceptTable.from_percepts(seen))
    previous = [
        match(d, r.attributes, G, name) if rng.random() < 0.7 else None
        for d, r in zip(DESCRIPTIONS, remembered, strict=True)
    ]
    rows = list(range(len(DESCRIPTIONS)))
    results = matches_from_compiled(index, compiled, rows, cols, previous, name)
    for row, col, memory, result in zip(rows, cols, previous, results, strict=True):
        merged = dict(seen[col].attributes)
        if memory is not None:  # what the previous match was computed on
            merged = {**remembered[row].attributes, **merged}
        expected = match(DESCRIPTIONS[row], merged, G, name)
        assert result.degrees == pytest.approx(dict(expected.degrees), abs=1e-12)
        assert result.unobserved == expected.unobserved
        assert result.possibility == pytest.approx(expected.possibility, abs=1e-12)
        assert result.necessity == pytest.approx(expected.necessity, abs=1e-12)


def test_cached_index_is_reused_until_the_grounding_changes():
    g = Grounding()
    g.register("small", PredicateGrounding("size", Trapezoid(0, 0, 0.3, 0.5)))
    descriptions = [the("small"), the("small", object_type="truck")]
    first = cached_index(descriptions, g)
    assert cached_index(list(descriptions), g) is first
    assert cached_index(descriptions[:1], g) is not first
    wide = PredicateGrounding("size", Trapezoid(0, 0, 2, 4))
    g.register("small", wide, "truck")  # what "small" means for a truck changed
    second = cached_index(descriptions, g)
    assert second is not first
    assert [grounding for _, grounding in second.keys][-1] is wide
