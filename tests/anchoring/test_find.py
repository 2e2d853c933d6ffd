import doctest
import importlib

import numpy as np
import pytest
from anchoring_cases import CHOCOLATE, COFFEE, cup, scene_grounding, suitcase

from anchoring.anchor import Anchor, AnchorStatus
from anchoring.description import a, the
from anchoring.find import (
    Ambiguous,
    FindParams,
    NotFound,
    SpatialPrior,
    find,
    select_best,
)
from anchoring.percept import InvalidPerceptError
from anchoring.predicates import UnknownPredicateError

G = scene_grounding()
BLACK, GREEN = [0.0, 0.0, 0.1], [0.33, 0.8, 0.6]


def suitcases():
    """Seed 001, Section 4.1: A large green, B and C small black."""
    return [
        suitcase("pA", [2.0, 1.0, 0.0], 0.9, GREEN),
        suitcase("pB", [3.0, -1.0, 0.0], 0.3, BLACK),
        suitcase("pC", [1.5, -0.5, 0.0], 0.3, BLACK),
    ]


def test_find_anchors_the_only_matching_percept():
    result = find("A", the("suitcase", "large", "green"), suitcases(), G)
    assert isinstance(result, Anchor)
    assert result.symbol == "A" and result.percept.id == "pA"
    assert result.status is AnchorStatus.GROUNDED and result.time_grounded == 0.0
    np.testing.assert_array_equal(result.position, [2.0, 1.0, 0.0])
    assert result.signature["shape"] == "suitcase"
    assert 0.0 < result.accuracy <= 1.0
    assert result.match.complete and result.match.possibility == 1.0


def test_definite_description_with_two_candidates_is_ambiguous():
    result = find("C", the("suitcase", "small", "black"), suitcases(), G)
    assert isinstance(result, Ambiguous)
    assert {c.percept.id for c in result.candidates} == {"pB", "pC"}
    assert result.distinguishing == frozenset()  # seen whole: nothing to observe


def test_indefinite_description_selects_by_the_selection_function():
    result = find("x", a("suitcase", "small", "black"), suitcases(), G)
    assert isinstance(result, Anchor) and result.percept.id in {"pB", "pC"}

    def nearest_to_robot(candidates):
        return min(candidates, key=lambda c: np.linalg.norm(c.percept.position()))

    params = FindParams(selection=nearest_to_robot)
    result = find("x", a("suitcase", "small", "black"), suitcases(), G, params)
    assert result.percept.id == "pC"


def test_two_identical_cups_are_ambiguous_until_smelled():
    # Seed 001, Section 1: the camera cannot tell coffee from chocolate.
    seen = [cup("p1", [1.0, 0.2, 0.8]), cup("p2", [1.0, -0.2, 0.8])]
    result = find("mycup", the("cup", "coffee"), seen, G)
    assert isinstance(result, Ambiguous)
    assert len(result.candidates) == 2
    assert result.distinguishing == {"coffee"}
    for c in result.candidates:
        assert (c.match.necessity, c.match.possibility) == (0.0, 1.0)
    smelled = [
        cup("p1", [1.0, 0.2, 0.8], odour=CHOCOLATE),
        cup("p2", [1.0, -0.2, 0.8], odour=COFFEE),
    ]
    result = find("mycup", the("cup", "coffee"), smelled, G)
    assert isinstance(result, Anchor) and result.percept.id == "p2"
    assert result.match.complete


def test_one_smelled_cup_is_not_enough_when_the_other_is_unknown():
    seen = [cup("p1", [1.0, 0.2, 0.8], odour=COFFEE), cup("p2", [1.0, -0.2, 0.8])]
    result = find("mycup", the("cup", "coffee"), seen, G)
    assert isinstance(result, Ambiguous)
    assert result.distinguishing == {"coffee"}


def test_margin_separates_clear_winners():
    seen = [
        suitcase("p1", [0, 0, 0], 0.3, BLACK),
        suitcase("p2", [1, 0, 0], 0.5, BLACK),  # small to degree 0.5
    ]
    strict = find("C", the("suitcase", "small", "black"), seen, G)
    assert isinstance(strict, Anchor) and strict.percept.id == "p1"
    loose = find(
        "C", the("suitcase", "small", "black"), seen, G, FindParams(margin=0.6)
    )
    assert isinstance(loose, Ambiguous)


def test_not_found_reports_the_best_degree():
    result = find("car1", the("car"), suitcases(), G)
    assert isinstance(result, NotFound) and result.best == 0.0
    assert isinstance(find("car1", the("car"), [], G), NotFound)


def test_excluded_percepts_are_skipped():
    result = find(
        "C", the("suitcase", "small", "black"), suitcases(), G, exclude={"pB"}
    )
    assert isinstance(result, Anchor) and result.percept.id == "pC"


def test_ungrounded_predicate_is_an_error_even_without_percepts():
    with pytest.raises(UnknownPredicateError, match="'striped'"):
        find("x", the("suitcase", "striped"), [], G)


def test_duplicate_percept_ids_are_an_error():
    p = suitcases()[0]
    with pytest.raises(InvalidPerceptError, match="twice"):
        find("A", the("suitcase"), [p, p], G)


def test_position_without_covariance_gets_the_default_std():
    from anchoring.percept import Percept

    p = Percept("p", "camera", 0.0, {"position": [1.0, 2.0], "shape": "cup"})
    result = find("x", the("cup"), [p], G, FindParams(default_position_std=0.2))
    np.testing.assert_allclose(result.state.position_cov, np.eye(2) * 0.04)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"tnorm": "max"}, "t-norm"),
        ({"min_degree": 0.0}, "min_degree"),
        ({"margin": 2.0}, "margin"),
        ({"velocity_std": 0.0}, "velocity_std"),
        ({"epsilon": -1.0}, "epsilon"),
    ],
)
def test_find_params_checks_fire(kw, message):
    with pytest.raises(ValueError, match=message):
        FindParams(**kw)


def test_select_best_needs_candidates():
    with pytest.raises(ValueError):
        select_best([])


def prior_at(x: float, y: float, std: float = 0.2) -> SpatialPrior:
    return SpatialPrior(np.array([x, y]), np.eye(2) * std**2)


@pytest.mark.parametrize(
    ("where", "chosen"), [((3.1, -0.9), "pB"), ((1.4, -0.4), "pC")]
)
def test_a_spatial_prior_tells_look_alikes_apart(where, chosen):
    # Seed 001, Sec. 4.1: B and C look alike; each is found at its expected place.
    for description in (
        a("suitcase", "small", "black"),
        the("suitcase", "small", "black"),
    ):
        result = find("x", description, suitcases(), G, prior=prior_at(*where))
        assert isinstance(result, Anchor) and result.percept.id == chosen


def test_a_spatial_prior_orders_equal_candidates_nearest_first():
    wide = prior_at(2.0, -0.7, std=2.0)  # both small black cases inside the gate
    result = find("x", a("suitcase", "small", "black"), suitcases(), G, prior=wide)
    assert result.percept.id == "pC"
    result = find("x", the("suitcase", "small", "black"), suitcases(), G, prior=wide)
    assert isinstance(result, Ambiguous)
    assert [c.percept.id for c in result.candidates] == ["pC", "pB"]


def test_nothing_inside_the_prior_gate_is_not_found():
    result = find(
        "x", a("suitcase", "small", "black"), suitcases(), G, prior=prior_at(0.0, 3.0)
    )
    assert isinstance(result, NotFound) and result.best == 0.0


def test_the_spatial_prior_checks_its_values():
    with pytest.raises(ValueError, match="finite vector"):
        SpatialPrior(np.array([np.nan, 0.0]), np.eye(2))
    with pytest.raises(ValueError, match="prior covariance"):
        SpatialPrior(np.array([0.0, 0.0]), np.eye(3))
    with pytest.raises(ValueError, match="probability"):
        SpatialPrior(np.array([0.0, 0.0]), np.eye(2), probability=1.0)
    with pytest.raises(ValueError, match="against a 2D prior"):
        prior_at(0.0, 0.0).distance2(np.array([1.0]), np.eye(1))


def test_doctests_pass():
    # anchoring.find is also the function the package exports: import the module.
    module = importlib.import_module("anchoring.find")
    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0
