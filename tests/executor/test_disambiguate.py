import pytest

import planner
from executor.verification.subproblem import identify_problem, witness


def test_the_sub_problem_plans_sensing_and_branches() -> None:
    sub = identify_problem("coffee", ["k0", "k1", "k2"], ["smell"])
    result = planner.solve(planner.read_problem_text(sub.domain, sub.problem))
    assert result.status is planner.Status.SOLVED
    assert result.sensing >= 2  # three candidates need two smells in the worst case
    assert planner.validate(result.task, result.plan).valid


def test_without_a_move_action_sensing_has_no_precondition() -> None:
    sub = identify_problem("tagged", ["a", "b"], ["read"], move=None)
    assert ":precondition" not in sub.domain
    assert "(:goal (exists (?c - candidate) (tagged ?c)))" in sub.problem


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("coffee", ["k0"], ["smell"]), "two or more"),
        (("coffee", ["k0", "k0"], ["smell"]), "two or more"),
        (("coffee", ["k0", "k1"], []), "no sensing action"),
        (("Coffee cup", ["k0", "k1"], ["smell"]), "not a PDDL name"),
    ],
)
def test_bad_sub_problems_are_refused(args, message) -> None:
    with pytest.raises(ValueError, match=message):
        identify_problem(*args)


@pytest.mark.parametrize(
    ("observations", "expected"),
    [
        ({"coffee k1": True}, "k1"),
        ({"coffee k0": False, "coffee k1": False}, "k2"),
        ({"coffee k0": False}, None),
        ({"coffee k0": True, "coffee k1": True}, None),
    ],
)
def test_witness(observations, expected) -> None:
    sub = identify_problem("coffee", ["k0", "k1", "k2"], ["smell"])
    assert witness(sub, observations) == expected
