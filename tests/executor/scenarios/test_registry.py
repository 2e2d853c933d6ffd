"""End to end: plan, anchor and execute the seed scenarios in their pybullet worlds."""

import ast
import math
from pathlib import Path

import pytest

import worlds
from executor.runner import PlanCache, run_in_world
from executor.scenario import Command, RunOption, Scenario, SummaryLines
from executor.scenarios import SCENARIOS, scenario
from executor.trace import Trace


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


def near(world, name: str) -> float:
    pose, (x, y, _) = world.true_pose(), world.true_position(name)
    return math.hypot(pose.x - x, pose.y - y)


@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_suitcase_ends_before_the_labelled_suitcase(seed, mode, plans) -> None:
    with worlds.make_world("suitcase", seed=seed) as world:
        trace = Trace()
        report = run_in_world(
            scenario("suitcase"), world, seed, mode, trace=trace, plans=plans
        )
        assert report.success, report.reason
        assert near(world, world.labelled) < 1.3
        # b and c are alike in the world model: symbol b denotes whichever small
        # black suitcase Find chose, so the label read decides the branch.
        observed = trace.of_kind("branch")[0]["observed"]["white-label b"]
        assert report.steps == (2 if observed else 3)
        # the goal check's acquisitions are counted apart from the paper's
        extra = report.verification["acquisitions"]
        assert report.mv_operations + extra == sum(world.counters.camera.values())
        assert report.mv_operations > 0
        assert report.hand_camera == sum(world.counters.hand_camera.values())


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_coffee_grasps_the_coffee_and_never_the_chocolate(seed, plans) -> None:
    with worlds.make_world("coffee", seed=seed) as world:
        trace = Trace()
        report = run_in_world(
            scenario("coffee"), world, seed, "absolute", trace=trace, plans=plans
        )
        assert report.success, report.reason
        held = [n for n in ("cup1", "cup2") if world._objects[n].held]
        assert held == [world.coffee_in]
        grasps = [r for r in trace.of_kind("step") if r["action"].startswith("grasp")]
        assert len(grasps) == 1
        assert trace.of_kind("ambiguity")[0]["distinguishing"] == ["coffee"]
        assert world.counters.nose >= 1


def test_report_json_has_the_run_keys(plans) -> None:
    with worlds.make_world("suitcase", seed=0) as world:
        data = run_in_world(scenario("suitcase"), world, 0, plans=plans).to_json()
    assert set(data) == {
        "scenario",
        "seed",
        "mode",
        "success",
        "steps",
        "mv_operations",
        "replans",
        "anchoring",
        "hand_camera",
        "failed_acquisitions",
        "goal",
        "verification",
    }
    assert {g["status"] for g in data["goal"]} <= {"sensed", "inferred", "assumed"}
    assert set(data["verification"]) == {
        "acquisitions",
        "steps",
        "sensing",
        "looks",
        "rechecks",
    }
    assert set(data["anchoring"]) == {"find", "track", "reacquire", "relative"}


def test_a_record_needs_a_name_and_a_world_factory() -> None:
    with pytest.raises(ValueError, match="world factory"):
        Scenario("", "", "", Path("."))
    with pytest.raises(ValueError, match="world must be an entry point"):
        Scenario("x", "help", "suitcase", Path("."))


def test_a_record_pickles_to_an_equal_record() -> None:
    import pickle

    for spec in SCENARIOS.values():
        assert pickle.loads(pickle.dumps(spec)) == spec


def test_the_registry_refuses_a_second_record_of_a_name() -> None:
    from executor.scenarios import register

    with pytest.raises(ValueError, match="registered already"):
        register(SCENARIOS["suitcase"])
    with pytest.raises(ValueError, match="not a scenario record"):
        register("executor.scenario:DEFAULT_SKILLS")


def test_every_entry_point_of_every_record_loads() -> None:
    from executor.configuration import AnchoringConfig
    from executor.scenario import load
    from executor.skills import SkillSet

    for spec in SCENARIOS.values():
        assert isinstance(load(spec.skills)(), SkillSet)
        if spec.anchoring is not None:
            assert isinstance(load(spec.anchoring), AnchoringConfig)
        if spec.extension is not None:
            assert callable(load(spec.extension))
        assert all(callable(load(e.run)) for e in spec.experiments)
        for command in spec.commands:
            assert callable(load(command.arguments)) and callable(load(command.run))
        if spec.summary is not None:
            assert isinstance(load(spec.summary), SummaryLines)
        domain, problem = spec.pddl_files()
        assert domain.is_file() and problem.is_file()


def test_a_bad_record_is_refused() -> None:
    world = "worlds.suitcase:SuitcaseWorld"
    with pytest.raises(ValueError, match="is not a RunOption"):
        Scenario("x", "help", world, Path("."), options={"wheels": 4})
    with pytest.raises(ValueError, match="'miss' is a fault knob"):
        Scenario(
            "x", "help", world, Path("."), options={"miss": RunOption("h", float, "m")}
        )
    roads = RunOption("h", bool, extension_param="constraint", flag=True)
    with pytest.raises(ValueError, match="has no extension"):
        Scenario("x", "help", world, Path("."), options={"no_roads": roads})
    with pytest.raises(ValueError, match="either a world parameter"):
        RunOption("h", int)
    twice = (Command("a", "h", "m:add", "m:run"),) * 2
    with pytest.raises(ValueError, match="repeated command names"):
        Scenario("x", "help", world, Path("."), commands=twice)
    with pytest.raises(ValueError, match="entry point"):
        Scenario(
            "x",
            "help",
            "worlds.suitcase:SuitcaseWorld",
            Path("."),
            skills="executor.skills",
        )
    with pytest.raises(ValueError, match="action 'pick-up': expected a skill name"):
        Scenario(
            "x",
            "help",
            "worlds.suitcase:SuitcaseWorld",
            Path("."),
            actions={"pick-up": ("grasp", 1)},
        )
    from executor.configuration import AnchoringConfig

    with pytest.raises(ValueError, match="retries"):
        AnchoringConfig(retries=-1)


#: Attributes of the anchoring manager that are configuration, given at construction.
CONFIGURATION = {"find_params", "track_params", "reacquire_params", "prediction"}


def test_no_module_assigns_configuration_into_a_built_manager() -> None:
    import ast

    root = Path(__file__).resolve().parents[3] / "executor"
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            targets = node.targets if isinstance(node, ast.Assign) else []
            for target in targets:
                if isinstance(target, ast.Attribute) and target.attr in (
                    CONFIGURATION | {"constraints"}
                ):
                    assert isinstance(target.value, ast.Name), path
                    assert target.value.id == "self", f"{path}: {ast.unparse(node)}"


#: The executor's internals: configuration reaches them through constructors,
#: and run state changes only through the methods of the object that holds it.
INTERNALS = ("core", "resolution", "skills", "verification")


def assigned_attributes(tree: ast.AST) -> list[ast.Attribute]:
    """Return every attribute an assignment (plain, augmented, annotated) writes."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
            targets = [node.target]
        else:
            continue
        for target in targets:
            out.extend(
                a
                for a in ast.walk(target)
                if isinstance(a, ast.Attribute) and isinstance(a.ctx, ast.Store)
            )
    return out


def test_the_executor_internals_assign_only_into_self() -> None:
    """No ``resolver.table = ...``, no swapped ``executor.skills``, no ``a.b.c = ...``."""
    root = Path(__file__).resolve().parents[3] / "executor"
    paths = [p for part in INTERNALS for p in sorted((root / part).rglob("*.py"))]
    assert len(paths) > 20
    for path in paths:
        tree = ast.parse(path.read_text(), filename=str(path))
        for attribute in assigned_attributes(tree):
            owner = attribute.value
            assert isinstance(owner, ast.Name) and owner.id == "self", (
                f"{path.relative_to(root.parent)}:{attribute.lineno} assigns "
                f"{ast.unparse(attribute)}"
            )


def test_the_assignment_checker_sees_assignments_into_collaborators() -> None:
    tree = ast.parse(
        "self.n += 1\nexecutor.skills = {}\nself.resolver.table = t\nx: int = 0\n"
    )
    written = [ast.unparse(a) for a in assigned_attributes(tree)]
    assert written == ["self.n", "executor.skills", "self.resolver.table"]


def test_the_library_run_gets_its_anchoring_at_construction() -> None:
    from executor.scenarios.library.skills import ANCHORING
    from tests.executor import cases

    run = cases.build(cases.boxes(), cases.table(), anchoring_config=ANCHORING)
    manager = run.resolver.manager
    assert manager.reacquire_params is ANCHORING.reacquire
    assert run.resolver.retries == 5


def help_of(argv: list[str], capsys) -> str:
    from executor.cli import main

    assert main([*argv, "--help"]) == 0
    return capsys.readouterr().out


def test_the_cli_makes_every_scenario_option_and_command(capsys) -> None:
    run_help = help_of(["run"], capsys)
    experiment_help = help_of(["experiment"], capsys)
    for spec in SCENARIOS.values():
        assert spec.name in run_help
        for name in spec.options:
            assert f"--{name.replace('_', '-')}" in run_help, spec.name
        for command in spec.commands:
            assert command.name in experiment_help, spec.name
            assert "usage: anchorplan experiment" in help_of(
                ["experiment", command.name], capsys
            )
