"""Find on partial matches (seed 001, Sec. 5.2): a hypothesis is not an anchor."""

import pytest
from anchoring_cases import CHOCOLATE, COFFEE, cup, scene_grounding

from anchoring.anchor import Anchor
from anchoring.description import a, the
from anchoring.find import (
    Ambiguous,
    FindParams,
    NotFound,
    find,
    find_hypotheses,
    find_verified,
    ground_hypotheses,
    missing_predicates,
)
from anchoring.hypotheses import Hypotheses, HypothesisStatus, Observed, rank_sensing
from anchoring.manager import Anchoring, EventKind
from anchoring.matching import match
from anchoring.predicates import PredicateGrounding, Trapezoid

G = scene_grounding()
G.register("white", PredicateGrounding("saturation", Trapezoid(0.0, 0.0, 0.15, 0.3)))
COFFEE_CUP = the("cup", "white", "coffee")


def test_one_visible_cup_is_grounded_by_default_but_says_what_is_missing():
    result = find("c", COFFEE_CUP, [cup("p1", [1.0, 0.2, 0.8], saturation=0.1)], G)
    assert isinstance(result, Anchor)  # the executor's partial-match phase verifies it
    assert missing_predicates(result) == {"coffee"}


def test_one_visible_cup_is_a_hypothesis_when_partial_matches_are_not_grounded():
    result = find_verified(
        "c", COFFEE_CUP, [cup("p1", [1.0, 0.2, 0.8], saturation=0.1)], G
    )
    assert isinstance(result, Hypotheses)
    assert result.status is HypothesisStatus.HYPOTHESIS
    assert result.ids == ("p1",) and missing_predicates(result) == {"coffee"}
    with pytest.raises(ValueError, match="not grounded.*coffee"):
        ground_hypotheses(result)


def test_a_noisy_saturation_outside_the_margin_still_leaves_two_hypotheses():
    # 1.0 against 0.53 "white": ``find`` would ground the first, never smelling.
    cups = [
        cup("p1", [1.0, 0.2, 0.8], saturation=0.1),
        cup("p2", [1.0, -0.2, 0.8], saturation=0.22),
    ]
    assert isinstance(find("c", COFFEE_CUP, cups, G), Anchor)
    result = find_verified("c", COFFEE_CUP, cups, G)
    assert isinstance(result, Hypotheses) and result.ids == ("p1", "p2")
    assert {o.predicate for o in rank_sensing(result)} == {"coffee"}
    # The nose settles it: p1 is chocolate, p2 coffee.
    smelled = {
        pid: match(COFFEE_CUP, {"odour": odour}, G).degrees["coffee"]
        for pid, odour in (("p1", CHOCOLATE), ("p2", COFFEE))
    }
    settled = result.updated(*(Observed(p, "coffee", d) for p, d in smelled.items()))
    assert settled.ids == ("p2",) and settled.status is HypothesisStatus.GROUNDED
    anchor = ground_hypotheses(settled)
    assert anchor.percept.id == "p2" and anchor.match.complete


def test_a_smelled_single_cup_is_grounded_in_strict_mode():
    one = [cup("p1", [1.0, 0.2, 0.8], odour=COFFEE, saturation=0.1)]
    result = find_verified("c", COFFEE_CUP, one, G)
    assert isinstance(result, Anchor) and result.match.complete


def test_smelled_look_alikes_are_ambiguous_in_strict_mode():
    two = [
        cup(f"p{i}", [1.0, y, 0.8], odour=COFFEE, saturation=0.1)
        for i, y in ((1, 0.2), (2, -0.2))
    ]
    result = find_verified("c", COFFEE_CUP, two, G)
    assert isinstance(result, Ambiguous) and result.distinguishing == frozenset()


def test_indefinite_partial_is_a_hypothesis_and_full_is_grounded():
    partial = [cup("p1", [1.0, 0.2, 0.8], saturation=0.1)]
    assert isinstance(find_verified("c", a("cup", "coffee"), partial, G), Hypotheses)
    assert isinstance(find_verified("c", a("cup"), partial, G), Anchor)


def test_hypotheses_returns_every_candidate_and_notfound_is_empty():
    cups = [cup("p1", [1.0, 0.2, 0.8], saturation=0.1)]
    assert find_hypotheses("c", COFFEE_CUP, cups, G).ids == ("p1",)
    assert find_hypotheses("c", COFFEE_CUP, [], G).status is HypothesisStatus.EMPTY
    assert isinstance(find_verified("c", COFFEE_CUP, [], G), NotFound)
    assert missing_predicates(NotFound("c", 0.0)) == frozenset()


def test_manager_reports_a_hypothesis_event():
    events = []
    manager = Anchoring(G)
    manager.subscribe(events.append)
    cups = [cup("p1", [1.0, 0.2, 0.8], saturation=0.1)]
    assert isinstance(manager.find_verified("c", COFFEE_CUP, cups), Hypotheses)
    assert [e.kind for e in events] == [EventKind.HYPOTHESIS]
    assert "c" not in manager.anchors
    assert isinstance(manager.find("c", COFFEE_CUP, cups), Anchor)  # find grounds it
    assert manager.anchors["c"].match.unobserved == {"coffee"}


def test_verified_find_keeps_finds_parameters():
    full = [cup("p1", [1.0, 0.2, 0.8], odour=COFFEE, saturation=0.1)]
    greyish = [cup("p2", [1.0, 0.2, 0.8], odour=COFFEE, saturation=0.2)]
    picky = FindParams(min_degree=0.9)
    assert isinstance(find_verified("c", COFFEE_CUP, full, G, picky), Anchor)
    assert isinstance(find_verified("c", COFFEE_CUP, greyish, G, picky), NotFound)
    assert isinstance(find_verified("c", COFFEE_CUP, full, G, exclude={"p1"}), NotFound)
