"""End to end: the seed papers' experiments, scored against the worlds' ground truth."""

import ast
import doctest
import importlib
import json
from pathlib import Path

import pytest

from anchoring.variance import VarianceConfig
from executor.cli import main
from executor.experiments import Experiment, Settings, experiments_of
from executor.experiments.runs import ModeSummary
from executor.plans import PlanCache
from executor.scenarios.coffee import experiment as coffee
from executor.scenarios.library import experiment as library
from executor.scenarios.suitcase import experiment as suitcase
from executor.scenarios.traffic import experiment as traffic

ROOT = Path(__file__).resolve().parents[2]
SEEDS = range(20)
#: Mode ``none`` (a fresh Find at every use) is the baseline; half the seeds keep the
#: test time down and include seeds 1 and 9, where the current image shows only the
#: chocolate cup when the second candidate is detected again (Find turns back to
#: where that candidate was anchored instead of taking the cup in view).
NONE_SEEDS = range(10)

#: Seeds on which the executor is known to miss, with the cause (none). Strict: an
#: entry whose seed passes makes the test fail, so the table cannot go stale.
SUITCASE_KNOWN: dict[int, str] = {}
COFFEE_NONE_KNOWN: dict[int, str] = {}


def known(table: dict[int, str], seeds) -> list:
    return [
        pytest.param(s, marks=pytest.mark.xfail(strict=True, reason=table[s]))
        if s in table
        else s
        for s in seeds
    ]


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


@pytest.fixture(scope="module")
def suitcases(plans) -> suitcase.SuitcaseResult:
    return suitcase.run(Settings(seeds=tuple(SEEDS), modes=("absolute",)), plans)


@pytest.mark.parametrize("seed", known(SUITCASE_KNOWN, SEEDS))
def test_suitcase_ends_before_the_labelled_case(seed, suitcases) -> None:
    (run,) = [r for r in suitcases.runs if r.seed == seed]
    assert run.report.success, run.report.reason
    assert run.ends_before == run.labelled
    assert run.report.steps == (2 if run.found_first else 3)


def test_suitcase_label_placements_both_occur_and_succeed(suitcases) -> None:
    good = [r for r in suitcases.runs if r.seed not in SUITCASE_KNOWN]
    for case in ("b", "c"):
        assert any(r.labelled == case and r.success for r in good)
    # Either branch of the plan is taken: the label is found at the first visit or not.
    assert {r.found_first for r in good if r.success} == {True, False}
    assert len(suitcases.plans) == 1 and "(gonear b) (observe b)" in suitcases.plans[0]


def test_suitcase_failures_are_exactly_the_known_ones(suitcases) -> None:
    assert {r.seed for r in suitcases.runs if not r.success} == set(SUITCASE_KNOWN)
    assert suitcases.met == (not SUITCASE_KNOWN)
    # A false success (the robot before an unlabelled case) is named as such.
    believed = any(r.report.success and not r.success for r in suitcases.runs)
    assert ("executor reports success" in suitcases.markdown()) == believed


@pytest.fixture(scope="module")
def cups(plans) -> tuple[coffee.CoffeeResult, coffee.CoffeeResult]:
    absolute = coffee.run(Settings(seeds=tuple(SEEDS), modes=("absolute",)), plans)
    none = coffee.run(Settings(seeds=tuple(NONE_SEEDS), modes=("none",)), plans)
    return absolute, none


@pytest.mark.parametrize("seed", SEEDS)
def test_coffee_holds_the_coffee_after_the_nose_disambiguated(seed, cups) -> None:
    (run,) = [r for r in cups[0].runs if r.seed == seed]
    assert run.report.success, run.report.reason
    assert run.evidence.held == run.evidence.coffee_in and not run.chocolate
    assert run.evidence.ambiguous and run.evidence.distinguishing == ("coffee",)
    assert run.evidence.disambiguated and run.evidence.smells >= 1


@pytest.mark.parametrize("seed", known(COFFEE_NONE_KNOWN, NONE_SEEDS))
def test_coffee_without_anchors_never_holds_the_chocolate(seed, cups) -> None:
    (run,) = [r for r in cups[1].runs if r.seed == seed]
    assert not run.chocolate and run.success


def test_coffee_both_cups_hold_the_coffee_on_some_seed(cups) -> None:
    absolute, none = cups
    assert {r.evidence.coffee_in for r in absolute.runs} == {"cup1", "cup2"}
    assert absolute.met and absolute.chocolate_grasps == 0
    assert none.chocolate_grasps == len(COFFEE_NONE_KNOWN)
    assert none.met == (not COFFEE_NONE_KNOWN)


def test_report_writes_every_section(tmp_path, capsys) -> None:
    out = tmp_path / "experiments.md"
    code = main(["experiment", "report", "--seeds", "1", "--out", str(out)])
    assert code in (0, 1)  # 1: a claim is not met on seed 0 (the document says which)
    text = out.read_text()
    for result_title in (
        suitcase.SuitcaseResult.title,
        coffee.CoffeeResult.title,
        traffic.TrafficResult.title,
        library.LibraryResult.title,
        "Variance of the relative anchor",
    ):
        assert f"## {result_title}" in text
    assert "anchorplan experiment report --seeds 1 --out" in text
    assert "| `suitcase` |" in text and "(:success)" in text
    assert "wrote" in capsys.readouterr().out


def test_report_only_prints_the_chosen_experiment(capsys) -> None:
    code = main(["experiment", "report", "--only", "variance"])
    text = capsys.readouterr().out
    assert code == 0
    assert text.startswith("# Experiments") and "## Variance" in text
    assert "## Suitcase" not in text and "| k |" in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--only", "nowhere"], "unknown experiment 'nowhere'"),
        (["--seeds", "0"], "argument --seeds: must be in 1..10000, got 0"),
        (["--out", "/nonexistent/dir/e.md"], "no directory for --out"),
        (["--out", "."], "is a directory"),
    ],
)
def test_report_bad_input_exits_2_with_one_line(argv, message, capsys) -> None:
    assert main(["experiment", "report", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_the_variance_experiment_runs_with_the_seeds_variances(capsys) -> None:
    argv = ["experiment", "variance", "--runs", "50", "--iterations", "3"]
    assert main([*argv, "--covariances", "seed"]) == 0
    assert "Book holder O2" in capsys.readouterr().out


def test_the_variance_experiment_tests_the_calibrated_variances(capsys) -> None:
    argv = ["experiment", "variance", "--runs", "50", "--iterations", "2", "--json"]
    assert main([*argv, "--detections", "6"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["covariances"] == "calibrated"
    assert result["cart_var"] != list(VarianceConfig().cart_var)  # the detector's


def test_settings_and_summaries_check_their_values() -> None:
    with pytest.raises(ValueError, match="at least one seed"):
        Settings(seeds=())
    with pytest.raises(ValueError, match="distinct"):
        Settings(seeds=(1, 1))
    with pytest.raises(ValueError, match="modes"):
        Settings(modes=("sideways",))
    with pytest.raises(ValueError, match="bad counts"):
        ModeSummary("none", 2, 3, 0.0, 0.0, {})
    with pytest.raises(ValueError, match="help"):
        Experiment("", "", "executor.scenarios.suitcase.experiment:run")


def test_every_registered_experiment_has_help_and_loads() -> None:
    from executor.scenario import load
    from executor.scenarios import SCENARIOS

    experiments = experiments_of(SCENARIOS.values())
    assert list(experiments) == [
        e.name for spec in SCENARIOS.values() for e in spec.experiments
    ]
    assert {"suitcase", "coffee", "library", "variance", "traffic"} <= set(experiments)
    assert all(e.help and callable(load(e.run)) for e in experiments.values())


@pytest.mark.parametrize(
    "name",
    [
        "executor.experiments",
        "executor.experiments.runs",
        "executor.experiments.report",
        "executor.scenarios.library.variance",
        "executor.scenarios.traffic.seeds",
        "executor.scenarios.library.experiment",
    ],
)
def test_doctests(name) -> None:
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0


#: The worlds' evaluator-only truth: only the experiments may read it.
TRUTH = {"held_object", "true_pose", "true_position", "labelled", "coffee_in"}


def test_only_the_evaluators_read_the_worlds_truth() -> None:
    for path in sorted((ROOT / "executor").rglob("*.py")):
        # The evaluators: the experiments' shared machinery and each scenario's
        # (its experiment and the robustness sweep's truth scorer).
        if "experiments" in path.parts or path.name in ("experiment.py", "truth.py"):
            continue
        tree = ast.parse(path.read_text(), filename=str(path))
        used = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
        assert not used & TRUTH, f"{path.relative_to(ROOT)} reads {used & TRUTH}"


def test_traffic_result_is_met_only_when_every_frame_is_car1() -> None:
    arm = {
        "seeds": 2,
        "successes": 2,
        "frames": 100,
        "referential_correctness": 1.0,
        "min_correctness": 1.0,
        "seeds_with_wrong_switch": 0,
        "wrong_frame_share": 0.0,
        "vetoes_per_run": 8.0,
        "frames_per_run": 50.0,
    }
    wrong = {**arm, "referential_correctness": 0.9, "seeds_with_wrong_switch": 2}
    assert traffic.TrafficResult(arm, wrong).met
    assert not traffic.TrafficResult(wrong, wrong).met
    assert "2/2 seeds switch" in traffic.TrafficResult(arm, wrong).measured()
    with pytest.raises(ValueError, match="no seeds"):
        traffic.TrafficResult({**arm, "seeds": 0}, arm)


def test_library_result_is_met_only_with_the_table_one_counts_and_every_book() -> None:
    def run(mode, mv, done=20):
        return library.LibraryRun(
            mode, mv, 200, done, 20, 0, True, ((1e-3, 1e-3),), (0.1,)
        )

    good = {"none": run("none", 160), "absolute": run("absolute", 82)}
    assert library.LibraryResult(good, 0).met
    assert not library.LibraryResult({**good, "none": run("none", 161)}, 0).met
    assert not library.LibraryResult({**good, "none": run("none", 160, done=19)}, 0).met
    assert "absolute 82" in library.LibraryResult(good, 0).measured()


def test_library_accuracy_mode_is_met_within_its_target_and_failures() -> None:
    def run(mode, mv, failed=0):
        return library.LibraryRun(
            mode, mv, 200, 20, 20, 0, True, (), (), failed_skills=failed
        )

    base = {"relative": run("relative", 42, failed=1)}
    assert library.LibraryResult({**base, "accuracy": run("accuracy", 30, 1)}, 0).met
    assert not library.LibraryResult({**base, "accuracy": run("accuracy", 31)}, 0).met
    worse = {**base, "accuracy": run("accuracy", 22, failed=2)}
    assert not library.LibraryResult(worse, 0).met
    assert not library.LibraryResult(base, 0, (worse,)).met
    assert "accuracy per book" in library.LibraryResult(worse, 0).markdown()
    with pytest.raises(ValueError, match="no mode"):
        library.LibraryResult({}, 0)
