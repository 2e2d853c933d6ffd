"""``anchorplan run suitcase --variant seed``: the seed's formulation, fail leaf included."""

from __future__ import annotations

import json

import pytest

import worlds
from executor.cli import main
from executor.runner import PlanCache, run_in_world, run_scenario
from executor.scenarios import scenario

from ...planner.test_allow_fail import SEED_PLAN


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


def run_with_label(label: str, seed: int, plans: PlanCache):
    with worlds.make_world("suitcase", seed=seed, variant="seed", label=label) as w:
        assert w.labelled == (None if label == "none" else label)
        return run_in_world(scenario("suitcase"), w, seed, plans=plans)


def test_the_seed_variant_plans_the_seeds_plan_and_fails_where_no_case_is_labelled(
    plans,
) -> None:
    report = run_with_label("none", 3, plans)
    assert report.plan == SEED_PLAN
    assert not report.success and report.replans == 0
    assert report.reason == (
        "the plan's (:fail) leaf: observed (white-label c) false, "
        "(white-label b) false, and from there no plan reaches the goal"
    )


@pytest.mark.parametrize("label", ["b", "c"])
def test_the_seed_variant_succeeds_where_a_case_is_labelled(label, plans) -> None:
    report = run_with_label(label, 3, plans)
    assert report.plan == SEED_PLAN
    assert report.success, report.reason
    assert {g.atom: g.holds for g in report.goal}[f"white-label {label}"] is True


def test_the_cli_exits_1_in_a_world_without_a_label(capsys) -> None:
    # Seed 0 draws no label in the seed variant (u in the last third).
    assert main(["run", "suitcase", "--variant", "seed", "--json"]) == 1
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert not data["success"] and "(:fail) leaf" in data["reason"]
    assert "run failed: the plan's (:fail) leaf" in captured.err


def test_the_default_variant_keeps_its_oneof_plan(plans) -> None:
    report = run_scenario(
        scenario("suitcase"), 0, plans=plans, options={"variant": "default"}
    )
    assert report.success and "(:fail)" not in report.plan
    assert report.plan == run_scenario(scenario("suitcase"), 0, plans=plans).plan


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "coffee", "--variant", "seed"], "takes no --variant"),
        (["run", "suitcase", "--variant", "nope"], "argument --variant: must be one of"),
    ],
)
def test_a_bad_variant_exits_2(argv, message, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_the_world_draws_b_c_or_none_in_the_seed_variant_and_keeps_the_default() -> (
    None
):
    drawn = set()
    for seed in range(12):
        with worlds.make_world("suitcase", seed=seed, variant="seed") as seeded:
            drawn.add(seeded.labelled)
            positions = {n: seeded.true_position(n) for n in "abc"}
        with worlds.make_world("suitcase", seed=seed) as default:
            assert default.labelled in {"b", "c"}
            # One draw for the label either way: the same room for the same seed.
            assert {n: default.true_position(n) for n in "abc"} == positions
    assert drawn == {"b", "c", None}


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"label": "none"}, "needs variant 'seed'"),
        ({"label": "a"}, "unknown suitcase label 'a'"),
        ({"variant": "oneof"}, "unknown suitcase variant 'oneof'"),
    ],
)
def test_the_world_refuses_a_label_its_problem_contradicts(params, message) -> None:
    with pytest.raises(ValueError, match=message):
        worlds.make_world("suitcase", seed=0, **params)
