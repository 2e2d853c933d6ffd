import pytest

from planner.belief.factored import count_worlds, initial_belief, initial_worlds
from planner.belief.progression import split
from planner.grounding.ground import GroundingError, ground
from planner.reading.pddl import read_problem

from ..cases import CASES, WORLDS


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_world_count(case):
    task = ground(read_problem(case.domain, case.problem))
    assert count_worlds(task) == case.worlds == len(initial_worlds(task))


def test_static_atoms_are_folded_and_hidden_ones_kept():
    task = ground(
        read_problem(WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl")
    )
    labels = {task.atom_label(i) for i in range(len(task.atoms))}
    assert "small b" not in labels  # static, known: folded into the formulas
    assert {"white-label b", "white-label c", "white-label a"} <= labels
    assert ("small", ("b",)) in task.static_true


def test_sensing_partitions_the_belief():
    task = ground(
        read_problem(WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl")
    )
    worlds = initial_belief(task)
    smell = task.actions[task.by_label["smell cup1"]]
    parts = split(smell, worlds)
    assert sorted(p.count for p in parts.values()) == [1, 1]
    assert sorted(s for p in parts.values() for s in p) == sorted(initial_worlds(task))


def test_numeric_fluents_are_refused():
    from unified_planning.shortcuts import Fluent, IntType, Problem

    problem = Problem("numeric")
    problem.add_fluent(Fluent("level", IntType()), default_initial_value=0)
    with pytest.raises(GroundingError, match="not Boolean"):
        ground(problem)
