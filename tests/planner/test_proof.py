"""A proven ``unsolvable`` carries its proof: the initial world, the relaxation, the search."""

from __future__ import annotations

import pytest

from planner import (
    PlanResult,
    Status,
    UnsolvableProof,
    read_problem,
    read_problem_text,
    result_to_json,
    solve,
)
from planner.validation.dead_ends import has_plan

from .cases import BENCH, WORLDS

ROCKSAMPLE = BENCH / "rocksample/RockSample8-14"

DOMAIN = """(define (domain lamps)
  (:requirements :strips :contingent)
  (:predicates (on) (wired) (done))
  (:action press :parameters () :precondition (wired) :effect (on))
  (:action finish :parameters () :precondition (on) :effect (done)))
"""


def test_a_world_without_any_plan_is_named_with_the_search_that_exhausted_it() -> None:
    problem = read_problem_text(
        DOMAIN,
        "(define (problem p) (:domain lamps) (:init (unknown (wired))) (:goal (done)))",
    )
    result = solve(problem, engine="pyperplan")
    assert result.status is Status.UNSOLVABLE and result.proven
    proof = result.proof
    assert proof is not None and proof.world == ()  # the world where (wired) is false
    assert "has no plan that reaches the goal" in proof.relaxation
    assert "exhausted" in proof.by
    assert result.message == f"no conditional plan exists: {proof}"
    assert "in the initial world where no hidden atom holds" in result.message
    document = result_to_json(result)
    assert document["proof"] == {
        "world": [],
        "relaxation": proof.relaxation,
        "by": proof.by,
    }


def test_every_world_dead_with_allow_fail_is_proven_too() -> None:
    problem = read_problem(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem-seed.pddl"
    )
    result = solve(problem, engine="pyperplan")
    assert result.status is Status.UNSOLVABLE and result.proof is not None
    assert all(atom.startswith("white-label") for atom in result.proof.world)


def test_an_incomplete_search_that_gives_up_carries_no_proof() -> None:
    result = PlanResult(Status.UNSOLVABLE, "pyperplan", 0.1, message="gave up")
    assert not result.proven and result.proof is None


def test_a_proof_belongs_to_an_unsolvable_result_only() -> None:
    proof = UnsolvableProof(("p",), "the world alone has no plan", "a search")
    with pytest.raises(ValueError, match="proof of unsolvability on a solved"):
        PlanResult(Status.SOLVED, "pyperplan", 0.1, proof=proof)
    with pytest.raises(ValueError, match="names its relaxation"):
        UnsolvableProof(("p",), "", "a search")


def test_constraints_without_any_world_are_an_error_not_a_proof() -> None:
    problem = read_problem_text(
        DOMAIN,
        "(define (problem p) (:domain lamps)"
        " (:init (oneof (wired) (on)) (or (not (wired))) (or (not (on))))"
        " (:goal (done)))",
    )
    result = solve(problem, engine="pyperplan")
    assert result.status is Status.ERROR and not result.proven
    assert "no initial world" in result.message


@pytest.mark.skipif(not ROCKSAMPLE.is_dir(), reason="no shared benchmark set")
def test_rocksample_8_14_is_unsolvable_in_the_world_where_every_rock_is_good() -> None:
    # Its problem file sets no (move-step ms0): the rover cannot move, and a good rock
    # away from its cell can never be sampled.
    result = solve(read_problem(ROCKSAMPLE / "d.pddl", ROCKSAMPLE / "p.pddl"))
    assert result.status is Status.UNSOLVABLE and result.proof is not None
    assert result.proof.world == tuple(sorted(f"good r{i}" for i in range(14)))
    task = result.task
    assert task is not None
    world = task.init
    for i, (name, _) in enumerate(task.atoms):
        if name == "good":
            world |= 1 << i
    assert has_plan(task, world) is False
    step0 = task.atoms.index(("move-step", ("ms0",)))
    assert not task.init >> step0 & 1  # why: the first move needs it
