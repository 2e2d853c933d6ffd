"""The sequential verdict, the reading log and the comparison of candidates."""

import math
from types import SimpleNamespace

import pytest

from executor.skills import Skill, SkillCall, SkillResult
from executor.symbols import symbol_table
from executor.verification.comparison import ReadingLog, compare, mean_agrees
from executor.verification.readings import (
    MAX_READINGS,
    READINGS,
    agreeing,
    sequential_verdict,
)
from worlds.coffee import DESCRIPTIONS, GROUNDING

ATOM = "coffee k0"
TABLE = symbol_table(
    GROUNDING, {**DESCRIPTIONS, "k0": {"type": "cup", "predicates": frozenset()}}
)


def scripted(readings):
    """Return a sensing skill that gives ``readings`` (degree, or None: clean air)."""
    queue = list(readings)

    def run(ctx, call):
        degree = queue.pop(0)
        if degree is None:
            return SkillResult(
                False, "clean air", degrees={ATOM: math.nan}, nothing=True
            )
        if abs(degree - 0.5) < 0.2:
            return SkillResult(False, "undecided", degrees={ATOM: degree})
        return SkillResult(
            True, observations={ATOM: degree >= 0.5}, degrees={ATOM: degree}
        )

    return Skill(run, senses=frozenset({"odour"}))


def read(readings, log=None):
    skill = agreeing(scripted(readings), log)
    call = SkillCall("smell", ("k0",), {}, (ATOM,))
    ctx = SimpleNamespace(table=TABLE, world=SimpleNamespace(time=0.0))
    return skill.run(ctx, call)


@pytest.mark.parametrize(
    "votes, verdict",
    [
        ([None, True, True, None, True, True, None, None, True], True),
        ([True, True, True], True),
        ([False, None, False, None, False], False),
        ([True, False, True, True], None),  # a lead of 2
        ([None] * MAX_READINGS, None),
        ([], None),
    ],
)
def test_a_verdict_leads_the_other_by_readings_unknowns_ignored(votes, verdict):
    assert sequential_verdict(votes, READINGS) == verdict


def test_undecided_readings_between_decided_ones_do_not_stop_a_verdict():
    # (?, T, T, ?, T, T, ...): five T, no F, though never three in a row
    result = read([0.6, 0.9, 0.95, 0.55, 0.9, 0.9, 0.6, 0.6, 0.9])
    assert result.success and result.observations == {ATOM: True}


def test_a_verdict_whose_mean_degree_is_undecided_is_no_verdict():
    # a biased unit's chocolate: three decided T, but its mean is 0.65
    readings = [0.34, 0.50, 0.83, 0.59, 0.80, 0.83, 0.45, 0.5, 0.5]
    result = read(readings)
    assert not result.success and "no verdict" in result.message
    assert not mean_agrees(readings[:6], True, 0.2)


def test_clean_air_readings_say_there_is_nothing_to_sense_and_are_logged():
    log = ReadingLog()
    result = read([None, 0.55, None, None, None, None], log)
    assert not result.success and result.nothing
    assert "nothing to sense there" in result.message
    assert log.vacant(ATOM) and log.evidence(ATOM) == 1  # the undecided one
    assert log.readings(ATOM) == 5 and math.isclose(log.mean(ATOM), 0.55)


def test_every_reading_goes_to_the_log_undecided_degrees_included():
    log = ReadingLog()
    result = read([0.1, 0.4, 0.05, 0.2], log)
    assert result.success and result.observations == {ATOM: False}
    assert log.degrees[ATOM] == [0.1, 0.4, 0.05, 0.2]


def test_the_comparison_needs_the_margin_and_enough_readings():
    assert compare({"a": [0.5, 0.4, 0.45], "b": [0.0, 0.02, 0.01]}, 4.0).chosen == "a"
    close = compare({"a": [0.5, 0.4, 0.45], "b": [0.2, 0.2, 0.2]}, 4.0)
    assert close.chosen is None and "margin" in close.why
    assert compare({"a": [0.9] * 3, "b": [0.0] * 2}, 4.0).chosen is None
    same = compare({"a": [0.1] * 3, "b": [0.1] * 3, "c": [0.1] * 3}, 0.4)
    assert same.chosen is None  # two of one odour are never told apart


def test_the_comparison_is_in_log_odds_where_probabilities_saturate():
    # a biased unit: coffee 0.13, chocolate 0.00 (a gap of 0.13 in probability)
    low = compare({"cup": [0.13, 0.15, 0.11], "choc": [1e-6, 1e-5, 0.0]}, 4.0)
    assert low.chosen == "cup" and low.means["cup"] - low.means["choc"] > 7.0
    # the same gap of probabilities mid-range is no evidence
    mid = compare({"cup": [0.63, 0.65, 0.61], "choc": [0.5, 0.52, 0.48]}, 4.0)
    assert mid.chosen is None
    # one extreme reading does not carry a mean (log-odds are clipped)
    one = compare({"cup": [0.3, 0.3, 0.3], "choc": [0.3, 0.3, 0.0]}, 4.0)
    assert one.chosen is None
    with pytest.raises(ValueError, match="two or more"):
        compare({"a": [0.5] * 3}, 0.4)
    with pytest.raises(ValueError, match="margin"):
        compare({"a": [0.5] * 3, "b": [0.1] * 3}, 0.0)


def test_an_atom_inferred_by_comparison_is_reported_so_never_sensed():
    from executor.core.outcome import GoalAtom
    from executor.core.state import RunState, Verification
    from executor.verification.goal_check import referents

    verification = Verification(
        inferred={"coffee the-coffee-cup", "coffee other"},
        compared={"coffee the-coffee-cup"},
    )
    goal = (GoalAtom("holding the-coffee-cup", "assumed", "effect"),)
    port = SimpleNamespace(state=RunState(verification=verification))
    extra = referents(port, goal)
    assert [g.to_json() for g in extra] == [
        {
            "atom": "coffee the-coffee-cup",
            "status": "inferred",
            "source": "inferred by comparison",
            "holds": True,
        }
    ]
