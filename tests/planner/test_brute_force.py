"""The planner against a brute-force AND-OR search on small random contingent problems.

No ``proven`` unsolvable where a plan exists (and the world a proof names truly has no
plan), every plan valid world by world under semantics written apart from the planner's,
and the status agrees with brute force wherever the planner finishes. Seeds 0-119 run by
default; ``--slow`` runs 2 000 fresh ones (10 000-11 999). The generator was developed on
seeds 1 000-1 499.
"""

from __future__ import annotations

import pytest

from planner import ActionNode, SenseNode

from .random_contingent import (
    Act,
    Effect,
    Lit,
    RandomProblem,
    brute_force,
    check,
    generate,
    runs,
    world_has_plan,
)

DEFAULT_SEEDS = range(0, 120)
SLOW_SEEDS = range(10_000, 12_000)

#: The key is in box 1 or 2; ``look1`` observes it and sets ``l1``, which ``take1`` needs.
KEYHUNT = RandomProblem(
    seed=0,
    visible=("l1", "l2", "got"),
    hidden=("k1", "k2"),
    init=frozenset(),
    oneof=((Lit("k1"), Lit("k2")),),
    disjunctions=(),
    unknown=(),
    actions=(
        Act("look1", (), (Effect((), Lit("l1")),), ("k1",)),
        Act("look2", (), (Effect((), Lit("l2")),), ("k2",)),
        Act("take1", (Lit("l1"), Lit("k1")), (Effect((), Lit("got")),)),
        Act("take2", (Lit("l2"), Lit("k2")), (Effect((), Lit("got")),)),
    ),
    goal=(Lit("got"),),
)


def test_brute_force_finds_the_plan_that_needs_a_sensing_effect() -> None:
    assert brute_force(KEYHUNT)
    assert all(world_has_plan(KEYHUNT, w) for w in KEYHUNT.worlds())


def test_brute_force_says_no_where_sensing_is_the_only_way_and_it_is_gone() -> None:
    blind = RandomProblem(
        **{
            **{f: getattr(KEYHUNT, f) for f in KEYHUNT.__dataclass_fields__},
            "actions": (
                Act("mark1", (), (Effect((), Lit("l1")),)),
                Act("mark2", (), (Effect((), Lit("l2")),)),
                *KEYHUNT.actions[2:],
            ),
        }
    )
    assert not brute_force(blind)  # each world has a plan, none works in both
    assert all(world_has_plan(blind, w) for w in blind.worlds())


def test_runs_checks_preconditions_branches_and_the_goal() -> None:
    good = SenseNode(
        "look1",
        ("k1",),
        (
            ((True,), ActionNode("take1", None)),
            (
                (False,),
                SenseNode("look2", ("k2",), (((True,), ActionNode("take2", None)),)),
            ),
        ),
    )
    assert runs(KEYHUNT, good) is None
    look2 = ActionNode("look2", ActionNode("take2", None))
    assert "no branch" in runs(KEYHUNT, SenseNode("look1", ("k1",), (((True,), None),)))
    assert "without branches" in runs(KEYHUNT, look2)
    assert "not applicable" in runs(KEYHUNT, ActionNode("take1", None))


def test_the_generator_covers_the_features() -> None:
    problems = [generate(s) for s in DEFAULT_SEEDS]
    assert all(len(p.worlds()) <= 16 for p in problems)
    sensing = [a for p in problems for a in p.actions if a.observes]
    assert any(a.effects for a in sensing) and any(not a.effects for a in sensing)
    actions = [a for p in problems for a in p.actions]
    assert any(e.condition for a in actions for e in a.effects)
    assert any(not lit.positive for a in actions for lit in a.pre)
    assert any(p.oneof for p in problems) and any(p.disjunctions for p in problems)


@pytest.mark.parametrize("seed", DEFAULT_SEEDS)
def test_the_planner_agrees_with_brute_force(seed: int) -> None:
    verdict = check(seed)
    assert verdict.unsound is None, verdict
    if verdict.status in ("solved", "unsolvable"):
        assert verdict.exists is None or verdict.exists == (verdict.status == "solved")


@pytest.mark.slow
def test_the_planner_agrees_with_brute_force_on_2000_fresh_seeds() -> None:
    verdicts = [check(seed) for seed in SLOW_SEEDS]
    unsound = [v for v in verdicts if v.unsound]
    assert not unsound, unsound[:5]
    decided = [v for v in verdicts if v.exists is not None]
    assert len(decided) >= 1900
