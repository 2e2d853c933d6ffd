import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring.description import a, the
from anchoring.hypotheses import (
    Excluded,
    Hypotheses,
    HypothesisStatus,
    Observed,
    Reacquired,
    Vacant,
    rank_sensing,
    rematch,
)
from anchoring.matching import MatchResult
from anchoring.percept import Percept

PREDICATES = ("p", "q", "r")


def blank(predicates=PREDICATES) -> MatchResult:
    """Return a match on which nothing is observed yet."""
    return MatchResult(0.0, 1.0, {}, frozenset(predicates))


def seen(**degrees) -> MatchResult:
    """Return a match with the given degrees observed, the rest of p, q, r not."""
    return rematch(blank(), degrees)


def percept(pid: str) -> Percept:
    return Percept(pid, "camera", 0.0, {"saturation": 0.1})


def held(*matches: MatchResult, definite=True, **kwargs) -> Hypotheses:
    description = (the if definite else a)(*PREDICATES)
    pairs = [(percept(f"c{i}"), m) for i, m in enumerate(matches)]
    return Hypotheses.of("x", description, pairs, **kwargs)


def test_one_partial_candidate_is_a_hypothesis_not_grounded():
    h = held(seen(p=1.0, q=1.0))
    assert h.status is HypothesisStatus.HYPOTHESIS
    assert h.missing == {"r"} and h.grounded() is None


def test_observing_the_missing_predicate_grounds_it():
    h = held(seen(p=1.0, q=1.0)).updated(Observed("c0", "r", 0.9))
    assert h.status is HypothesisStatus.GROUNDED
    assert h.grounded().id == "c0" and h.best.match.possibility == 0.9


def test_observing_it_false_prunes_the_candidate():
    h = held(seen(p=1.0, q=1.0), seen(p=0.9, q=1.0)).updated(Observed("c0", "r", 0.1))
    assert h.ids == ("c1",) and h.pruned == {"c0"}
    assert h.status is HypothesisStatus.HYPOTHESIS  # c1 is still unsmelled


def test_fully_observed_look_alikes_are_ambiguous():
    h = held(seen(p=1.0, q=1.0, r=1.0), seen(p=1.0, q=0.95, r=1.0))
    assert h.status is HypothesisStatus.AMBIGUOUS and h.missing == frozenset()


def test_a_partial_rival_keeps_a_full_match_a_hypothesis():
    h = held(seen(p=0.95, q=1.0, r=1.0), seen(p=1.0, q=1.0))
    assert h.best.id == "c1"  # ranked by possibility
    assert h.status is HypothesisStatus.HYPOTHESIS
    assert h.updated(Excluded("c1", "veto")).status is HypothesisStatus.GROUNDED


def test_a_clear_winner_over_the_margin_is_grounded():
    h = held(seen(p=1.0, q=1.0, r=1.0), seen(p=0.6, q=1.0, r=1.0))
    assert h.status is HypothesisStatus.GROUNDED and h.grounded().id == "c0"


def test_indefinite_is_grounded_by_any_full_match():
    h = held(seen(p=1.0, q=1.0), seen(p=0.7, q=1.0, r=1.0), definite=False)
    assert h.status is HypothesisStatus.GROUNDED and h.grounded().id == "c1"
    assert held(seen(p=1.0), definite=False).status is HypothesisStatus.HYPOTHESIS


def test_reacquired_takes_the_new_degrees():
    h = held(seen(p=1.0)).updated(Reacquired("c0", seen(q=0.8, r=0.7)))
    assert dict(h.best.match.degrees) == {"p": 1.0, "q": 0.8, "r": 0.7}
    assert h.best.match.necessity == 0.7


def test_no_candidates_is_empty_and_floor_filters():
    assert held().status is HypothesisStatus.EMPTY and held().best is None
    assert held(seen(p=0.2)).ids == ()  # below min_degree: never a candidate


def test_evidence_on_a_stranger_is_an_error_on_a_pruned_one_ignored():
    h = held(seen(p=1.0)).updated(Excluded("c0", "vetoed"))
    assert h.updated(Observed("c0", "q", 1.0)) == h
    with pytest.raises(ValueError, match="no candidate 'zz'"):
        h.updated(Observed("zz", "q", 1.0))


def test_evidence_on_a_predicate_outside_the_description_is_an_error():
    with pytest.raises(ValueError, match="not in the description"):
        held(seen(p=1.0)).updated(Observed("c0", "smelly", 1.0))


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Observed("c0", "p", 1.5), "degree"),
        (lambda: held(seen(p=1.0), tnorm="max"), "t-norm"),
        (lambda: held(seen(p=1.0), min_degree=0.0), "min_degree"),
        (lambda: held(seen(p=1.0), margin=2.0), "margin"),
        (lambda: Hypotheses("x", the("p"), held(seen(p=1.0)).candidates * 2), "repeat"),
    ],
)
def test_invalid_values_are_refused(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_extended_adds_later_candidates_and_refuses_old_ones():
    h = held(seen(p=1.0, q=1.0, r=1.0))
    more = h.extended([(percept("new"), seen(p=1.0, q=1.0))])
    assert more.ids == ("c0", "new") and more.status is HypothesisStatus.HYPOTHESIS
    with pytest.raises(ValueError, match="already considered"):
        more.extended([(percept("c0"), seen(p=1.0))])


def test_rank_sensing_prefers_the_decisive_observation():
    # c0 misses only r: smelling it decides; c1 misses q and r: either is weaker.
    h = held(seen(p=1.0, q=1.0), seen(p=1.0))
    ranked = rank_sensing(h)
    assert (ranked[0].predicate, ranked[0].percept_id) == ("r", "c0")
    assert {(o.predicate, o.percept_id) for o in ranked} == {
        ("r", "c0"),
        ("q", "c1"),
        ("r", "c1"),
    }
    assert rank_sensing(h, predicates={"q"})[0].percept_id == "c1"
    assert rank_sensing(held(seen(p=1.0, q=1.0, r=1.0))) == ()


# Property tests: random candidates, random evidence.

degree = st.floats(0.0, 1.0)
candidate = st.dictionaries(st.sampled_from(PREDICATES), degree, max_size=3)
evidence_item = st.one_of(
    st.builds(
        Observed,
        st.sampled_from([f"c{i}" for i in range(5)]),
        st.sampled_from(PREDICATES),
        degree,
    ),
    st.builds(Excluded, st.sampled_from([f"c{i}" for i in range(5)]), st.just("v")),
)


def build(candidates, tnorm="min") -> Hypotheses:
    return held(*(rematch(blank(), c, tnorm) for c in candidates), tnorm=tnorm)


def applicable(h: Hypotheses, items):
    known = set(h.ids)
    return [e for e in items if e.percept_id in known]


@settings(max_examples=150, deadline=None)
@given(
    st.lists(candidate, min_size=1, max_size=5),
    st.lists(evidence_item, max_size=12),
    st.sampled_from(["min", "product"]),
)
def test_degrees_stay_in_unit_interval_and_pruning_never_adds(cands, items, tnorm):
    h = build(cands, tnorm)
    after = h.updated(*applicable(h, items))
    assert set(after.ids) <= set(h.ids)
    assert set(after.ids) | after.pruned == set(h.ids) | h.pruned
    for hyp in after.candidates:
        m = hyp.match
        assert 0.0 <= m.necessity <= m.possibility <= 1.0
        assert m.possibility >= after.min_degree
        assert all(0.0 <= d <= 1.0 for d in m.degrees.values())
    if after.candidates:
        assert math.isclose(sum(after.probabilities), 1.0)
        assert 0.0 <= after.entropy <= math.log2(len(after)) + 1e-9


@settings(max_examples=150, deadline=None)
@given(st.lists(candidate, min_size=1, max_size=5), st.data())
def test_evidence_consistent_with_one_candidate_leaves_it_on_top(cands, data):
    h = build(cands)
    target = data.draw(st.sampled_from(h.ids)) if h.ids else None
    if target is None:
        return
    items = [Observed(target, q, 1.0) for q in PREDICATES]
    items += [Observed(i, "p", 0.0) for i in h.ids if i != target]
    items = data.draw(st.permutations(items))
    after = h.updated(*items)
    assert after.ids == (target,)
    assert after.status is HypothesisStatus.GROUNDED


@settings(max_examples=150, deadline=None)
@given(
    st.lists(candidate, min_size=1, max_size=5),
    st.lists(evidence_item, max_size=10),
    st.data(),
)
def test_independent_evidence_commutes(cands, items, data):
    h = build(cands)
    # Independent: at most one item per (candidate, predicate); an exclusion
    # concerns the whole candidate, so it is the only item on it.
    chosen: dict[tuple[str, str], object] = {}
    excluded = set()
    for e in applicable(h, items):
        if isinstance(e, Excluded):
            if not any(k[0] == e.percept_id for k in chosen):
                excluded.add(e.percept_id)
                chosen[(e.percept_id, "*")] = e
        elif e.percept_id not in excluded:
            chosen.setdefault((e.percept_id, e.predicate), e)
    ordered = list(chosen.values())
    shuffled = data.draw(st.permutations(ordered))
    assert h.updated(*ordered) == h.updated(*shuffled)


@settings(max_examples=150, deadline=None)
@given(st.lists(candidate, min_size=1, max_size=5))
def test_sensing_gain_is_between_zero_and_the_entropy(cands):
    h = build(cands)
    for option in rank_sensing(h):
        assert -1e-12 <= option.gain <= h.entropy + 1e-9
        assert 0.0 <= option.expected_count <= len(h)
        hyp = next(c for c in h.candidates if c.id == option.percept_id)
        assert option.predicate in hyp.match.unobserved


@settings(max_examples=150, deadline=None)
@given(
    st.lists(candidate, min_size=1, max_size=5),
    st.lists(st.sampled_from([f"c{i}" for i in range(5)]), max_size=5),
    st.lists(evidence_item, max_size=6),
)
def test_a_vacant_candidate_is_pruned_and_only_it(cands, vacant, items):
    h = build(cands).updated(*applicable(build(cands), items))
    empty = [Vacant(pid, "odour") for pid in vacant if pid in set(h.ids)]
    after = h.updated(*empty)
    gone = {v.percept_id for v in empty}
    assert set(after.ids) == set(h.ids) - gone  # every other candidate stays
    assert after.pruned == h.pruned | gone
    kept = {c.id: c.match for c in h.candidates if c.id not in gone}
    assert {c.id: c.match for c in after.candidates} == kept  # degrees untouched
    assert after.updated(*empty).ids == after.ids  # pruning again changes nothing
