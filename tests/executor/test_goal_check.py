"""End to end: a world that contradicts the problem's ``oneof`` is no success.

The crates of docs/custom-domain.md: ``(oneof (marked left) (marked right))``, but neither crate
carries a label here. Looking at one and finding no label, the plan infers that
the other is marked and drives to it; that inferred goal atom is checked at the
end, found false, and the run fails naming the contradiction. The check runs
the problem's own sensing action, so a skill wrapping ``(look-at ?r ?x)`` gets
both of its arguments.
"""

import math
from dataclasses import replace

import pytest

from executor.api import run_problem
from executor.knowledge import KnowledgeBase, KnowledgeError
from executor.skills import (
    SKILLS,
    Needs,
    Skill,
    SkillCall,
    SkillConfig,
    SkillResult,
    gonear,
    observe,
)
from tests.executor.scenarios.crates.world import DESCRIPTIONS, GROUNDING, HERE
from worlds.custom import CustomWorld, box
from worlds.layout import Layout, Placed

#: The crates' domain, problem and tables (the tests' crates scenario's).
DOMAIN = (HERE / "domain.pddl").read_text(encoding="utf-8")
PROBLEM = (HERE / "problem.pddl").read_text(encoding="utf-8")


def crate(name, x, y, label, readable=True):
    spec = box(name, "crate", (0.3, 0.4, 0.3), (0.1, 0.3, 0.9, 1.0), label=label)
    return Placed(replace(spec, readable_front=readable), x, y, yaw=math.atan2(-y, -x))


#: The action table binding the domain's names to the default skills.
TABLE = {"drive-to": ("gonear", (1,)), "look-at": ("observe", (1,))}


def on_the_crate(skill):
    """Return a two-argument wrapper running ``skill`` on ``(robot, crate)``'s crate."""

    def run(ctx, call: SkillCall) -> SkillResult:
        return skill(ctx, replace(call, args=call.args[1:]))

    return run


#: The same, as skills named after the actions: wrappers declaring what they sense.
WRAPPERS = {
    **SKILLS,
    "drive-to": Skill(on_the_crate(gonear), arity=2, needs=Needs(targets=(1,))),
    "look-at": Skill(
        on_the_crate(observe), arity=2, senses={"label"}, needs=Needs(targets=(1,))
    ),
}


def run(west: bool, east: bool, east_readable: bool = True, wrapped: bool = False):
    layout = Layout(
        objects=(
            crate("west", 2.0, 0.5, west),
            crate("east", 2.0, -0.5, east, east_readable),
        )
    )
    with CustomWorld(layout, name="crates", grounding=GROUNDING, seed=0) as world:
        return run_problem(
            DOMAIN,
            PROBLEM,
            world,
            grounding=GROUNDING,
            descriptions=DESCRIPTIONS,
            skills=WRAPPERS if wrapped else None,
            actions=None if wrapped else TABLE,
            skill_config=SkillConfig(standoff={"crate": 1.0}),
            expected={"left": (2.0, 0.5), "right": (2.0, -0.5)},
        )


def test_no_key_in_any_box_is_an_honest_failure():
    outcome = run(False, False)
    assert not outcome.success
    assert (
        "marked right" in outcome.reason and "contradict the problem" in outcome.reason
    )
    assert outcome.observations == {"marked left": False, "marked right": False}


@pytest.mark.parametrize("wrapped", [False, True])
def test_the_inferred_box_is_checked_and_reported_sensed(wrapped):
    outcome = run(False, True, wrapped=wrapped)
    assert outcome.success, outcome.reason
    status = {g.atom: g.status for g in outcome.goal}
    assert status == {"marked right": "sensed", "near me right": "assumed"}
    assert outcome.verification["sensing"] == 1


def test_an_inferred_atom_no_viewpoint_can_measure_fails_the_run():
    # The east crate is marked, but no reader can see its label from anywhere:
    # the inference stays unconfirmed after detecting it again and looking from
    # four other sides, so the run does not claim it.
    outcome = run(False, True, east_readable=False)
    assert not outcome.success
    assert "marked right (inferred) could not be confirmed" in outcome.reason
    assert "4 other viewpoint(s)" in outcome.reason
    assert outcome.observations["marked left"] is False


def test_a_contradicted_inference_is_corrected_or_refused():
    kb = KnowledgeBase(DOMAIN, PROBLEM)
    kb.observe("marked left", False)
    assert kb.how_known("marked right") == "inferred"
    with pytest.raises(KnowledgeError, match="contradict the problem"):
        kb.correct("marked right", False)


def test_the_problem_names_its_sensing_actions():
    kb = KnowledgeBase(DOMAIN, PROBLEM)
    assert kb.sensing_actions("marked right") == ("look-at me right",)
    assert kb.sensing_actions("near me right") == ()
    assert kb.sensing_actions("no such atom") == ()
