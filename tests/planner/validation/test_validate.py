from planner.grounding.ground import ground
from planner.plan import ActionNode, SenseNode
from planner.reading.pddl import read_problem
from planner.validation.validate import validate

from ..cases import WORLDS


def suitcase_task():
    return ground(
        read_problem(WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl")
    )


def test_sensing_before_going_near_fails_at_the_first_step():
    plan = SenseNode(
        "observe c", ("white-label c",), (((True,), None), ((False,), None))
    )
    report = validate(suitcase_task(), plan)
    assert not report.valid
    first = report.first_failure()
    assert first.step == 0 and first.action == "observe c"
    assert first.reason == "precondition does not hold"


def test_a_plan_that_ignores_the_label_fails_in_some_worlds():
    report = validate(suitcase_task(), ActionNode("gonear c", None))
    assert not report.valid and 0 < report.reached < report.total_worlds
    assert {f.reason for f in report.failures} == {"the goal does not hold"}


def test_missing_branch_is_reported():
    plan = ActionNode(
        "gonear c", SenseNode("observe c", ("white-label c",), (((True,), None),))
    )
    report = validate(suitcase_task(), plan)
    assert any("no branch" in f.reason for f in report.failures)


def test_sensing_a_known_outcome_is_reported():
    known = ActionNode(
        "gonear c",
        SenseNode(
            "observe c",
            ("white-label c",),
            (
                ((True,), None),
                (
                    (False,),
                    ActionNode(
                        "gonear b",
                        SenseNode("observe b", ("white-label b",), (((True,), None),)),
                    ),
                ),
            ),
        ),
    )
    report = validate(suitcase_task(), known)
    assert [f.reason for f in report.failures] == ["senses an outcome already known"]


def test_unknown_action_is_named():
    report = validate(suitcase_task(), ActionNode("fly c", None))
    assert report.first_failure().reason == "unknown or never applicable action"


def test_sampling_beyond_the_limit_says_so():
    plan = ActionNode(
        "gonear c",
        SenseNode(
            "observe c",
            ("white-label c",),
            (((True,), None), ((False,), ActionNode("gonear b", None))),
        ),
    )
    report = validate(suitcase_task(), plan, max_worlds=2, seed=3)
    assert report.sampled and report.checked == 2 and report.total_worlds == 4
    assert report.valid
