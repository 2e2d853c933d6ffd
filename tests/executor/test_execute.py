import json
import math

import pytest

from executor.core.executor import Executor
from executor.errors import SetupError
from executor.runner import PlanCache
from executor.skills import SKILLS, SkillConfig
from planner import ActionNode, SenseNode
from tests.executor import cases

PRIOR = {"p": (3.0, 0.0), "q": (3.0, -0.8), "big": (3.0, 0.8)}

#: gonear p, observe p ? tagged p: true -> goal; false -> gonear q.
TAGGED = ActionNode(
    "gonear p",
    SenseNode(
        "observe p",
        ("tagged p",),
        (((True,), None), ((False,), ActionNode("gonear q", None))),
    ),
)

FETCH = ActionNode("gonear the-sweet-box", ActionNode("grasp the-sweet-box", None))


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


def executor(world, mode="absolute", **kwargs) -> Executor:
    return cases.build(
        world,
        cases.table(),
        mode=mode,
        skill_config=SkillConfig(default_standoff=0.45),
        expected=PRIOR,
        **kwargs,
    )


def distance_to(world, name: str) -> float:
    pose, obj = world.pose_belief(), world.objects[name].position
    return math.hypot(pose.x - obj[0], pose.y - obj[1])


@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
@pytest.mark.parametrize(("tagged", "steps"), [("p", 2), ("q", 3)])
def test_the_observation_picks_the_branch(tagged, steps, mode) -> None:
    world = cases.boxes(tagged=tagged)
    run = executor(world, mode)
    outcome = run.execute(TAGGED)
    assert outcome.success, outcome.reason
    assert outcome.steps == steps
    assert outcome.observations == {"tagged p": tagged == "p"}
    assert distance_to(world, tagged) == pytest.approx(0.45, abs=1e-6)
    branches = run.trace.of_kind("branch")
    assert branches[0]["observed"] == {"tagged p": tagged == "p"}


def test_absolute_anchors_are_reacquired_after_a_move() -> None:
    world = cases.boxes(tagged="p")
    run = executor(world, "absolute")
    assert run.execute(TAGGED).success
    assert run.resolver.counts["find"] == 1
    assert run.resolver.counts["reacquire"] == 1


def test_no_anchoring_finds_again_for_every_use() -> None:
    world = cases.boxes(tagged="q")
    run = executor(world, "none")
    assert run.execute(TAGGED).success
    assert run.resolver.counts["find"] == 3  # p, p again, q
    assert run.resolver.counts["reacquire"] == 0


@pytest.mark.parametrize("sweet", ["p", "q"])
def test_an_ambiguous_definite_description_is_resolved_by_sensing(sweet, plans) -> None:
    world = cases.boxes(sweet=sweet)
    run = executor(world, solver=plans)
    outcome = run.execute(FETCH)
    assert outcome.success, outcome.reason
    assert world.held == sweet
    assert outcome.observations["sweet the-sweet-box"] is True
    assert run.trace.of_kind("ambiguity")[0]["distinguishing"] == ["sweet"]
    assert world.counters.nose >= 1


def test_ambiguity_without_a_sensor_for_it_fails_with_the_reason(plans) -> None:
    skills = {k: v for k, v in SKILLS.items() if k != "smell"}
    outcome = executor(cases.boxes(), skills=skills, solver=plans).execute(FETCH)
    assert not outcome.success
    assert "no registered skill senses ['sweet']" in outcome.reason


@pytest.mark.parametrize(
    ("plan", "message"),
    [
        (ActionNode("fly p", None), "no skill registered for action 'fly'"),
        (ActionNode("gonear ghost", None), "'ghost' has no symbolic description"),
        (ActionNode("gonear p q", None), "takes 1 argument"),
    ],
)
def test_bad_plans_are_refused_before_the_first_step(plan, message) -> None:
    world = cases.boxes()
    with pytest.raises(SetupError, match=message):
        executor(world).execute(plan)
    assert world.commands == [] and world.counters.total_vision() == 0


def test_a_failed_skill_ends_the_run_with_its_reason() -> None:
    world = cases.boxes(fail_commands={0: "wheels stuck"})
    outcome = executor(world).execute(TAGGED)
    assert not outcome.success
    assert "gonear p failed: wheels stuck" in outcome.reason
    assert outcome.steps == 1


def test_an_observation_without_a_branch_is_reported() -> None:
    only_true = ActionNode(
        "gonear p", SenseNode("observe p", ("tagged p",), (((True,), None),))
    )
    outcome = executor(cases.boxes(tagged="q")).execute(only_true)
    assert not outcome.success and "no branch" in outcome.reason


def test_an_object_out_of_sight_fails_with_the_reason() -> None:
    outcome = executor(cases.boxes(hidden={"p", "q"})).execute(TAGGED)
    assert not outcome.success and "nothing in view matches" in outcome.reason


def test_the_label_out_of_range_is_a_failed_observation() -> None:
    world = cases.boxes()
    far = SkillConfig(default_standoff=2.5)
    run = cases.build(world, cases.table(), skill_config=far, expected=PRIOR)
    outcome = run.execute(TAGGED)
    assert not outcome.success and "could not measure tagged p" in outcome.reason


def test_the_trace_is_json_lines_of_known_kinds() -> None:
    run = executor(cases.boxes(tagged="q"))
    run.execute(TAGGED)
    kinds = {r["kind"] for r in run.trace.records}
    assert {"step", "branch", "anchoring", "acquisition", "event", "outcome"} <= kinds
    for record in run.trace.records:
        json.dumps(record)
    steps = [r["action"] for r in run.trace.of_kind("step")]
    assert steps == ["gonear p", "observe p", "gonear q"]


def test_unknown_mode_is_a_setup_error() -> None:
    with pytest.raises(SetupError, match="unknown mode"):
        executor(cases.boxes(), mode="magic")


def test_an_anchor_observed_while_standing_still_is_tracked() -> None:
    import worlds
    from executor.skills import Skill, SkillResult

    def look(ctx, call):
        seen = ctx.current_percept(call.args[0])
        return SkillResult(seen is not None, "" if seen else "not in view")

    def pause(ctx, call):
        ctx.world.apply(worlds.Wait(0.5))
        return SkillResult(True)

    skills = {**SKILLS, "look": Skill(look), "pause": Skill(pause, arity=0)}
    plan = ActionNode("look p", ActionNode("pause", ActionNode("look p", None)))
    world = cases.boxes()
    run = executor(world, skills=skills)
    outcome = run.execute(plan)
    assert outcome.success, outcome.reason
    assert run.resolver.counts["find"] == 1
    assert run.resolver.counts["track"] == 1
    assert world.counters.camera["box"] == 2


def test_acquisition_events_reach_the_context_module() -> None:
    run = executor(cases.boxes(tagged="p"))
    assert run.execute(TAGGED).success
    events = [r["event"] for r in run.trace.of_kind("event")]
    assert events[0] == "task_started" and events[-1] == "task_finished"
    assert events.count("acquisition_succeeded") == 2  # gonear p, observe p
    failed = executor(cases.boxes(hidden={"p", "q"})).execute(TAGGED)
    assert not failed.success


def test_needs_pick_what_is_anchored_and_roles_are_traced() -> None:
    from executor.skills import OBSTACLE, TARGET, Needs, Skill, SkillResult

    world = cases.boxes(tagged="p")
    seen = {}

    def look(ctx, call) -> SkillResult:
        seen.update(call.anchors)
        return SkillResult(True)

    # "mark p q" needs only q (a target) and p (an obstacle): never "tag".
    skills = {"mark": Skill(look, arity=3, needs=Needs(targets=(1,), obstacles=(0,)))}
    run = executor(world, skills=skills)
    outcome = run.execute(ActionNode("mark p q tag", None))
    assert outcome.success, outcome.reason
    assert set(seen) == {"p", "q"}
    (step,) = run.trace.of_kind("step")
    assert step["roles"] == {"q": TARGET, "p": OBSTACLE}
    # An argument without a description is fine when no skill needs it anchored;
    # a needed argument position beyond the action's is a setup error.
    skills = {"mark": Skill(look, arity=3, needs=Needs(targets=(5,)))}
    with pytest.raises(SetupError, match="needs argument 5"):
        executor(world, skills=skills).execute(ActionNode("mark p q tag", None))


def test_a_move_drops_the_images() -> None:
    world = cases.boxes(tagged="p")
    run = executor(world)
    run.resolver.acquire("box")
    run.resolver.acquire("box")  # the same image: the robot stood still
    assert world.counters.camera["box"] == 1
    run.resolver.robot_moved()
    run.resolver.acquire("box")
    assert world.counters.camera["box"] == 2
