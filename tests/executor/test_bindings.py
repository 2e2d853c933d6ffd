"""Actions bound to skills by an explicit table; skills of any arity; setup errors."""

import pytest

import anchoring
from executor.core.executor import Executor
from executor.errors import SetupError
from executor.skills import (
    SKILLS,
    Binding,
    Needs,
    Skill,
    SkillCall,
    SkillConfig,
    SkillError,
    SkillResult,
    bindings,
    position_of,
)
from planner import ActionNode, SenseNode
from tests.executor import cases

PRIOR = {"p": (3.0, 0.0), "q": (3.0, -0.8), "big": (3.0, 0.8)}

#: The domain's own names: (drive r p) (look r p) ? tagged p.
RENAMED = ActionNode(
    "drive robot p",
    SenseNode(
        "look robot p",
        ("tagged p",),
        (((True,), None), ((False,), ActionNode("drive robot q", None))),
    ),
)
TABLE = {"drive": ("gonear", (1,)), "look": ("observe", (1,))}


def executor(world, **kwargs) -> Executor:
    return cases.build(
        world,
        cases.table(),
        skill_config=SkillConfig(default_standoff=0.45),
        expected=PRIOR,
        **kwargs,
    )


@pytest.mark.parametrize("tagged", ["p", "q"])
def test_actions_run_through_the_table_with_their_argument_positions(tagged) -> None:
    world = cases.boxes(tagged=tagged)
    outcome = executor(world, actions=TABLE).execute(RENAMED)
    assert outcome.success, outcome.reason
    assert outcome.observations == {"tagged p": tagged == "p"}
    # ``robot`` is never anchored: only the skills' arguments are.
    assert world.counters.total_vision() > 0


def test_every_missing_skill_is_named_at_once() -> None:
    plan = ActionNode("fly p", ActionNode("swim q", ActionNode("drive robot p", None)))
    world = cases.boxes()
    with pytest.raises(SetupError) as error:
        executor(world, actions={"drive": ("teleport", (1,))}).execute(plan)
    message = str(error.value)
    assert "actions 'drive' (as 'teleport'), 'fly', 'swim'" in message
    assert world.commands == []


@pytest.mark.parametrize(
    ("plan", "actions", "message"),
    [
        # the default skill takes one argument: a setup error, not a ValueError
        (ActionNode("drive robot p", None), {"drive": "gonear"}, "takes 1 argument"),
        (ActionNode("drive p", None), TABLE, r"positions \(1,\)"),
    ],
)
def test_wrong_arity_is_a_setup_error_before_the_first_step(
    plan, actions, message
) -> None:
    world = cases.boxes()
    with pytest.raises(SetupError, match=message):
        executor(world, actions=actions).execute(plan)
    assert world.commands == [] and world.counters.total_vision() == 0


def test_a_skill_of_any_arity_declares_which_arguments_are_anchored() -> None:
    seen: list[tuple[str, ...]] = []

    def note(ctx, call: SkillCall) -> SkillResult:
        seen.append((call.args, tuple(call.anchors)))
        return SkillResult(True)

    skills = {**SKILLS, "note": Skill(note, arity=None, needs=Needs(targets=(1,)))}
    world = cases.boxes()
    plan = ActionNode("note a p b c", ActionNode("note x q", None))
    outcome = executor(world, skills=skills).execute(plan)
    assert outcome.success, outcome.reason
    assert seen == [(("a", "p", "b", "c"), ("p",)), (("x", "q"), ("q",))]


def test_a_bad_table_entry_is_a_setup_error() -> None:
    with pytest.raises(SetupError, match="expected a skill name"):
        executor(cases.boxes(), actions={"drive": 3})
    with pytest.raises(ValueError, match="positions"):
        Binding("gonear", (-1,))
    assert bindings({"go": "gonear"}) == {"go": Binding("gonear")}


def test_an_anchor_without_a_position_fails_the_step_not_the_run() -> None:
    anchor = anchoring.Anchor(
        symbol="cart",
        description=anchoring.describe(("red",), object_type="cart"),
        percept=None,
        signature={},
        state=None,
        time=0.0,
        time_grounded=0.0,
        status=anchoring.AnchorStatus.GROUNDED,
        accuracy=0.0,
    )
    call = SkillCall("take-from-cart", ("book1", "l1"), {"cart": anchor})
    with pytest.raises(SkillError, match="has no position"):
        position_of(call, "cart")
    # The library's skills use the same helper: a SkillError, which the executor
    # reports as the step's failure (a ValueError would end the run in a traceback).
    from executor.scenarios.library.skills import LibrarySkills

    with pytest.raises(SkillError, match="has no position"):
        LibrarySkills().take_from_cart(None, call)  # type: ignore[arg-type]


@pytest.mark.parametrize("tracks", [False, True])
def test_only_a_tracking_skill_sees_the_manager(tracks) -> None:
    seen = []

    def peek(ctx, call: SkillCall) -> SkillResult:
        seen.append((ctx.manager is not None, ctx.image is not None))
        return SkillResult(True)

    skills = {**SKILLS, "peek": Skill(peek, tracks=tracks)}
    outcome = executor(cases.boxes(), skills=skills).execute(ActionNode("peek p", None))
    assert outcome.success, outcome.reason
    assert seen == [(tracks, tracks)]
