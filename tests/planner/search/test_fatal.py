"""Goal-destroying conditional effects made preconditions (wumpus's d-dead domain)."""

import pytest

from planner.grounding.ground import ground
from planner.reading.pddl import read_problem
from planner.search.fatal import fatal_atoms, without_fatal_effects
from planner.solve import Status, solve
from planner.validation.validate import validate

from ..cases import BENCH

W05 = BENCH / "wumpus" / "wumpus05"

pytestmark = pytest.mark.skipif(
    not W05.is_dir(), reason="the shared benchmark set is not here"
)


def test_the_deadly_move_needs_the_cell_known_safe():
    task = ground(read_problem(W05 / "d-dead.pddl", W05 / "p.pddl"))
    alive = task.atoms.index(("alive", ()))
    assert fatal_atoms(task) >> alive & 1
    rewritten = without_fatal_effects(task)
    # Moves into a cell whose safety is hidden (the others' condition folded away).
    risky = [a.index for a in task.actions if a.name == "move" and a.conditional]
    hidden_safe = {
        task.atoms[a][1][0] for a in task.hidden if task.atoms[a][0] == "safe"
    }
    assert len(hidden_safe) == 6
    entering = [
        a.index for a in task.actions if a.name == "move" and a.args[1] in hidden_safe
    ]
    assert risky == entering and len(risky) == 22  # the six cells' 22 neighbours
    for i in risky:
        move = rewritten.actions[i]
        safe = task.atoms.index(("safe", (move.args[1],)))
        assert not move.conditional and ("atom", safe) in move.pre[1]
    unchanged = ground(read_problem(W05 / "d.pddl", W05 / "p.pddl"))
    assert without_fatal_effects(unchanged) is unchanged


def test_d_dead_is_solved_and_the_plan_valid_in_the_task_as_given():
    result = solve(read_problem(W05 / "d-dead.pddl", W05 / "p.pddl"), timeout=60)
    assert result.status is Status.SOLVED
    assert result.task is not None
    assert any(a.conditional for a in result.task.actions)  # the task as given
    report = validate(result.task, result.plan)
    assert report.valid and report.checked == report.total_worlds == 216
