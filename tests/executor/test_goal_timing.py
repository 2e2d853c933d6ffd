"""A goal atom about what the last step takes into the hand is checked before it.

Three boxes, one holds the key (a label read from close by), the goal is to
hold it. When the plan looked into two boxes and found nothing, it infers the
third holds the key and picks it up: held, its front is out of the camera's
view, so the check at the end could not confirm it. The check runs before the
pick-up instead, and the atom counts as sensed.
"""

import pytest

from executor.api import run_problem
from executor.double import ScriptedObject, ScriptedWorld
from executor.skills import SKILLS, Skill, grasp
from executor.trace import Trace
from tests.executor.test_explore import GROUNDING as COLOURS

DOMAIN = """(define (domain keybox)
  (:requirements :strips :typing :conditional-effects :contingent)
  (:types robot box)
  (:predicates (red ?b - box) (green ?b - box) (blue ?b - box) (has-key ?b - box)
               (near ?r - robot ?b - box) (holding ?r - robot ?b - box))
  (:action go-to :parameters (?r - robot ?b - box)
    :effect (and (near ?r ?b)
                 (forall (?y - box) (when (not (= ?y ?b)) (not (near ?r ?y))))))
  (:action look-in :parameters (?r - robot ?b - box) :precondition (near ?r ?b)
    :observe (has-key ?b))
  (:action pick-up :parameters (?r - robot ?b - box) :precondition (near ?r ?b)
    :effect (holding ?r ?b)))"""
PROBLEM = """(define (problem keybox-1) (:domain keybox)
  (:objects me - robot rbox gbox bbox - box)
  (:init (red rbox) (green gbox) (blue bbox)
         (oneof (has-key rbox) (has-key gbox) (has-key bbox)))
  (:goal (exists (?b - box) (and (has-key ?b) (holding me ?b)))))"""
HUE = {"rbox": 5.0, "gbox": 120.0, "bbox": 225.0}
GROUNDING = {
    "box": {
        **COLOURS["box"],
        "has-key": {"attribute": "label", "membership": "flag", "params": (0.5,)},
    }
}
DESCRIPTIONS = {
    name: {"type": "box", "predicates": frozenset({colour})}
    for name, colour in zip(HUE, ("red", "green", "blue"), strict=True)
}
ACTIONS = {
    "go-to": ("gonear", (1,)),
    "look-in": ("observe", (1,)),
    "pick-up": ("grasp", (1,)),
}


def boxes(key: str | None) -> ScriptedWorld:
    """Return the three boxes 0.2 m apart; ``key`` names the one with the label."""
    return ScriptedWorld(
        ScriptedObject(
            name,
            "box",
            (3.0, 0.2 * (i - 1), 0.5),
            {"hue": hue},
            label=name == key,
            graspable=True,
        )
        for i, (name, hue) in enumerate(HUE.items())
    )


def run(world, skills=None, trace=None):
    return run_problem(
        DOMAIN,
        PROBLEM,
        world,
        grounding=GROUNDING,
        descriptions=DESCRIPTIONS,
        actions=ACTIONS,
        skills=skills,
        trace=trace,
    )


@pytest.mark.parametrize("key", sorted(HUE))
def test_the_box_picked_up_holds_the_key_and_that_was_sensed(key) -> None:
    world = boxes(key)
    outcome = run(world)
    assert outcome.success, outcome.reason
    assert world.held == key
    (atom,) = [g for g in outcome.goal if g.atom == f"has-key {key}"]
    assert atom.status == "sensed" and atom.holds
    assert atom.source in ("observed", f"checked before pick-up me {key}")


def test_the_inferred_box_is_checked_before_it_is_picked_up() -> None:
    checked = []
    for key in HUE:
        trace = Trace()
        outcome = run(boxes(key), trace=trace)
        (atom,) = [g for g in outcome.goal if g.atom == f"has-key {key}"]
        if atom.source.startswith("checked before"):
            checked.append(key)
            steps = [r["action"] for r in trace.records if r["kind"] == "step"]
            verify = next(
                i for i, r in enumerate(trace.records) if r["kind"] == "verify"
            )
            picks = [
                i
                for i, r in enumerate(trace.records)
                if r["kind"] == "step" and r["action"].startswith("pick-up")
            ]
            assert picks and verify < picks[-1], steps
            assert outcome.verification["sensing"] >= 1
    assert len(checked) == 1  # the box the plan infers by elimination


def test_no_key_in_any_box_fails_before_anything_is_picked_up() -> None:
    world = boxes(None)
    outcome = run(world)
    assert not outcome.success
    assert "observed false" in outcome.reason and "contradict" in outcome.reason
    assert world.held is None


def test_a_grasp_that_does_not_say_it_holds_leaves_the_check_to_the_end() -> None:
    # Without holds=(0,), the check after the pick-up cannot see the held box.
    checked = []
    for key in HUE:
        world = boxes(key)
        outcome = run(world, skills={**SKILLS, "grasp": Skill(grasp)})
        (atom,) = [g for g in outcome.goal if g.atom == f"has-key {key}"]
        if atom.source != "observed":
            checked.append(key)
            assert not outcome.success
            assert "could not be confirmed" in outcome.reason
    assert len(checked) == 1


def test_holds_names_argument_positions() -> None:
    with pytest.raises(ValueError, match="not an argument"):
        Skill(grasp, holds=(1,))
    with pytest.raises(ValueError, match="argument positions"):
        Skill(grasp, holds=(True,))
    assert Skill(grasp, arity=2, holds=(1,)).held(("me", "box")) == ("box",)
