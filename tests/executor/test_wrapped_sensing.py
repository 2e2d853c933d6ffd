"""Verification senses through the problem's own sensing action and the action table.

The crates' domain, whose ``(look-at ?r ?x)`` observes ``(marked ?x)``, with a task
of a definite description: "the marked crate", blue and marked, the label read
from close by. With both crates in view it is an ambiguity, told apart by a
sub-plan; with one, a partial match, its candidate sensed before it is grounded.
Either way each candidate is sensed as ``look-at me CANDIDATE``: a skill named
after the action wrapping ``observe`` gets both arguments, and a table binding
``look-at`` to ``observe`` gets the crate.
"""

import math
from dataclasses import replace

import pytest

from executor.api import run_problem
from executor.knowledge import KnowledgeBase
from executor.sensing import SensingAction, sensing_actions
from executor.skills import Needs, Skill, SkillConfig, gonear, observe
from executor.trace import Trace
from tests.executor.scenarios.crates.world import GROUNDING, HERE
from worlds.custom import CustomWorld, box
from worlds.layout import Layout, Placed

DOMAIN = (HERE / "domain.pddl").read_text(encoding="utf-8")
TASK = """(define (problem the-marked-crate) (:domain crates)
  (:objects me - robot the-marked - crate)
  (:init (blue the-marked) (marked the-marked))
  (:goal (near me the-marked)))"""
DESCRIPTIONS = {
    "the-marked": {"type": "crate", "predicates": frozenset({"blue", "marked"})}
}
TABLE = {"drive-to": ("gonear", (1,)), "look-at": ("observe", (1,))}

#: Where the crates stand: both in view (west at y 0.5, east at y -0.5), or one
#: ahead and one behind the robot's start.
SCENES = {
    "ambiguity": (("west", 2.0, 0.5, False), ("east", 2.0, -0.5, True)),
    "partial": (("west", -2.0, 0.3, False), ("east", 2.0, 0.0, True)),
}


def crate(name, x, y, label):
    spec = box(
        name,
        "crate",
        (0.3, 0.4, 0.3),
        (0.1, 0.3, 0.9, 1.0),
        label=label,
        readable_front=True,
    )
    return Placed(spec, x, y, yaw=math.atan2(-y, -x))


def wrappers(calls):
    """Return skills named after the domain's actions, each wrapping a default one."""

    def on_the_crate(skill):
        def run(ctx, call):
            calls.append((call.name, call.args))
            return skill(ctx, replace(call, args=call.args[1:]))

        return run

    return {
        "drive-to": Skill(on_the_crate(gonear), arity=2, needs=Needs(targets=(1,))),
        "look-at": Skill(
            on_the_crate(observe), arity=2, senses={"label"}, needs=Needs(targets=(1,))
        ),
    }


def run(scene, wrapped):
    calls: list[tuple[str, tuple[str, ...]]] = []
    trace = Trace()
    layout = Layout(objects=tuple(crate(*c) for c in SCENES[scene]))
    with CustomWorld(layout, name="crates", grounding=GROUNDING, seed=0) as world:
        outcome = run_problem(
            DOMAIN,
            TASK,
            world,
            grounding=GROUNDING,
            descriptions=DESCRIPTIONS,
            skills=wrappers(calls) if wrapped else None,
            actions=None if wrapped else TABLE,
            skill_config=SkillConfig(standoff={"crate": 1.0}),
            trace=trace,
        )
    steps = [r["action"] for r in trace.records if r["kind"] == "step"]
    return outcome, steps, calls


@pytest.mark.parametrize("wrapped", [True, False])
def test_an_ambiguity_is_told_apart_by_the_problems_own_sensing_action(wrapped):
    outcome, steps, calls = run("ambiguity", wrapped)
    assert outcome.success, outcome.reason
    assert outcome.observations["marked the-marked-k1-0"] is False
    assert outcome.observations["marked the-marked-k1-1"] is True
    assert "look-at me the-marked-k1-0" in steps
    assert "look-at me the-marked-k1-1" in steps
    if wrapped:
        assert ("look-at", ("me", "the-marked-k1-1")) in calls
        assert calls[-1] == ("drive-to", ("me", "the-marked"))


@pytest.mark.parametrize("wrapped", [True, False])
def test_a_partial_match_is_sensed_by_the_problems_own_sensing_action(wrapped):
    outcome, steps, calls = run("partial", wrapped)
    assert outcome.success, outcome.reason
    assert outcome.observations["marked the-marked-h1"] is True
    assert "look-at me the-marked-h1" in steps
    if wrapped:
        assert ("look-at", ("me", "the-marked-h1")) in calls


def test_the_knowledge_base_lists_the_domains_sensing_actions():
    # The task's "marked" is static, so no ground action observes it; the
    # domain's action does, its robot filled with the problem's.
    kb = KnowledgeBase(DOMAIN, TASK)
    assert kb.sensing_actions("marked the-marked") == ()
    assert kb.sensing == (
        SensingAction("look-at", "marked", ("me", None), frozenset({"crate"})),
    )


DOMAIN_OF_SUBTYPES = """(define (domain d)
  (:types robot thing - object box - thing)
  (:constants arm - robot)
  (:predicates (red ?x - thing) (full ?b - box) (near ?x) (lit))
  (:action look :parameters (?r - robot ?x - thing) :observe (red ?x))
  (:action weigh :parameters (?b - box ?r - robot)
    :observe (and (full ?b) (lit)))
  (:action peek :parameters (?a ?x) :observe (near ?x))
  (:action go :parameters (?x - thing) :effect (near ?x)))"""
PROBLEM_OF_SUBTYPES = """(define (problem p) (:domain d)
  (:objects me - robot b1 - box t1 - thing)
  (:init) (:goal (near b1)))"""


def test_parameters_are_filled_by_type_and_subtypes_accepted():
    found = {
        a.name: a for a in sensing_actions(DOMAIN_OF_SUBTYPES, PROBLEM_OF_SUBTYPES)
    }
    assert sorted(found) == ["look", "weigh"]  # peek's ?a: untyped, no ground action
    assert found["look"].step("k0") == "look arm k0"  # the constant comes first
    assert found["look"].takes("box") and not found["look"].takes("robot")
    assert found["weigh"].step("k0") == "weigh k0 arm"
    assert found["weigh"].accepts == {"box"}


def test_an_untyped_parameter_is_filled_from_a_ground_action():
    ground = [("peek", ("me", "b1"))]
    (peek,) = [
        a
        for a in sensing_actions(DOMAIN_OF_SUBTYPES, PROBLEM_OF_SUBTYPES, ground)
        if a.name == "peek"
    ]
    assert peek.step("k0") == "peek me k0" and peek.accepts is None


@pytest.mark.parametrize(
    "args", [("me", "you"), (None, None)], ids=["none-open", "two-open"]
)
def test_a_sensing_action_leaves_exactly_one_place_open(args):
    with pytest.raises(ValueError, match="exactly one argument"):
        SensingAction("look", "red", args)
