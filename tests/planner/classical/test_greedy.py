"""The greedy best-first search with h_add, for worlds breadth-first search cannot cover."""

from __future__ import annotations

import time

import pytest

from planner.belief.factored import initial_belief
from planner.classical.engines import CallStatus
from planner.classical.greedy import GreedySearch
from planner.classical.state_space import key_actions
from planner.grounding.ground import GroundAction, GroundTask, ground
from planner.reading.pddl import read_problem_text

from ..cases import BENCH

CHAIN = """(define (domain chain) (:requirements :strips :typing) (:types n)
  (:predicates (at ?x - n) (next ?x ?y - n) (got ?x - n) (prize ?x - n))
  (:action step :parameters (?x ?y - n) :precondition (and (at ?x) (next ?x ?y))
    :effect (and (not (at ?x)) (at ?y)))
  (:action take :parameters (?x - n) :precondition (and (at ?x) (prize ?x))
    :effect (got ?x)))"""


def chain(goal: str, length: int = 4) -> GroundTask:
    nodes = " ".join(f"n{i}" for i in range(length))
    links = " ".join(f"(next n{i} n{i + 1})" for i in range(length - 1))
    problem = f"""(define (problem p) (:domain chain) (:objects {nodes} - n)
      (:init (at n0) {links} (prize n{length - 1})) (:goal {goal}))"""
    return ground(read_problem_text(CHAIN, problem))


def greedy_for(task: GroundTask, expansions: int = 100) -> GreedySearch:
    ordinary = [a for a in task.actions if not a.is_sensing]
    always, by_atom = key_actions(ordinary)

    def candidates(state: int) -> list[GroundAction]:
        found = list(always)
        for atom, keyed in by_atom.items():
            if state >> atom & 1:
                found.extend(keyed)
        return found

    return GreedySearch(ordinary, len(task.atoms), candidates, expansions)


def goal_atoms(task: GroundTask) -> tuple[int, ...]:
    parts = task.goal[1] if task.goal[0] == "and" else (task.goal,)
    return tuple(p[1] for p in parts)


def test_h_add_counts_the_steps_of_the_relaxed_chain() -> None:
    task = chain("(got n3)")
    greedy = greedy_for(task)
    # Three steps to n3, then take: 1 + 2 + 3 for the cells, plus the take.
    assert greedy.estimate(task.init, goal_atoms(task)) == 4
    assert greedy.estimate(task.init, ()) == 0


def test_it_finds_a_plan_that_reaches_the_goal() -> None:
    task = chain("(got n3)")
    result = greedy_for(task).search(task.init, goal_atoms(task), time.monotonic() + 10)
    assert result.status is CallStatus.SOLVED
    state = task.init
    for index in result.plan:
        assert task.actions[index].test(state)
        state = task.actions[index].apply(state)
    assert task.goal_test(state)
    assert [task.actions[i].label for i in result.plan] == [
        "step n0 n1",
        "step n1 n2",
        "step n2 n3",
        "take n3",
    ]


def test_a_goal_unreachable_in_the_relaxation_is_proven_unsolvable() -> None:
    task = chain("(got n3)")
    greedy = greedy_for(task)
    at_n0 = task.atoms.index(("at", ("n0",)))
    state = task.init
    for label in ("step n0 n1", "step n1 n2"):
        state = task.actions[task.by_label[label]].apply(state)
    # The links go one way: from n2, no action makes (at n0) true, even relaxed.
    assert greedy.estimate(state, (at_n0,)) is None
    result = greedy.search(state, (at_n0,), time.monotonic() + 10)
    assert result.status is CallStatus.UNSOLVABLE


def test_past_its_budget_it_gives_up() -> None:
    task = chain("(got n9)", length=10)
    result = greedy_for(task, expansions=2).search(
        task.init, goal_atoms(task), time.monotonic() + 10
    )
    assert result.status is CallStatus.GAVE_UP


def test_a_budget_below_one_is_refused() -> None:
    task = chain("(got n3)")
    with pytest.raises(ValueError, match="at least 1"):
        greedy_for(task, expansions=0)


@pytest.mark.skipif(not (BENCH / "clog").is_dir(), reason="no shared benchmark set")
def test_cloghuge_worlds_are_planned_one_delivery_after_another() -> None:
    from planner.reading.pddl import read_problem

    folder = BENCH / "clog" / "cloghuge"
    task = ground(read_problem(folder / "d.pddl", folder / "p.pddl"))
    greedy = greedy_for(task, expansions=2_000)
    assert greedy.usable
    goal = goal_atoms(task)
    for world in initial_belief(task).spread(3):
        state = world
        for k in range(1, len(goal) + 1):  # the goals the conditional search asks for
            result = greedy.search(state, goal[:k], time.monotonic() + 60)
            assert result.status is CallStatus.SOLVED
            for index in result.plan:
                state = task.actions[index].apply(state)
            assert all(state >> g & 1 for g in goal[:k])
        assert task.goal_test(state)
