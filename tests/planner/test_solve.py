import pytest

from planner import to_lisp
from planner.plan import ActionNode, SenseNode, iter_nodes
from planner.solve import Status
from planner.validation.validate import validate

from .cases import BENCH, CASES, WORLDS


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_every_plan_validates_on_every_world(case, solve_cached):
    _, result = solve_cached(case.domain, case.problem, case.engine)
    assert result.status is Status.SOLVED, result.message
    report = validate(result.task, result.plan)
    assert report.valid, report.failures[:3]
    assert report.checked == report.total_worlds == case.worlds
    assert report.reached == case.worlds
    has_sensing = any(isinstance(n, SenseNode) for n in iter_nodes(result.plan))
    assert has_sensing == case.branches


def test_suitcase_plan_is_the_papers_up_to_symmetry(solve_cached):
    _, result = solve_cached(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl"
    )
    lisp = to_lisp(result.plan)
    first, second = ("b", "c") if lisp.startswith("((gonear b)") else ("c", "b")
    assert lisp == (
        f"((gonear {first}) (observe {first}) (if ((white-label {first} . true)) (:success)) "
        f"(if ((white-label {first} . false)) ((gonear {second}) (:success))))"
    )


def test_coffee_plan_smells_before_it_grasps(solve_cached):
    _, result = solve_cached(
        WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl"
    )
    root = result.plan
    assert isinstance(root, ActionNode) and root.action.startswith("gonear")
    assert isinstance(root.next, SenseNode) and root.next.action.startswith("smell")


def test_classical_problem_gives_a_plan_without_branches(solve_cached, tmp_path):
    from worlds.library.problem_pddl import library_problem

    problem = tmp_path / "library-2.pddl"
    problem.write_text(library_problem(2))
    _, result = solve_cached(WORLDS / "library/domain.pddl", problem)
    assert result.status is Status.SOLVED
    nodes = list(iter_nodes(result.plan))
    assert all(isinstance(n, ActionNode) for n in nodes)
    assert validate(result.task, result.plan).valid
    assert sum(n.action.startswith("catalog-book") for n in nodes) == 2


def test_ctp_plans_grow_linearly(solve_cached):
    sizes = []
    for k in (3, 5, 7):
        _, result = solve_cached(
            BENCH / "ctp/domain.pddl", BENCH / f"ctp/chain/p{k}.pddl"
        )
        assert result.status is Status.SOLVED
        assert validate(result.task, result.plan).valid
        sizes.append(result.nodes)
    # worlds grow 8 -> 32 -> 128; shared sub-plans keep the node count linear in k
    assert sizes[2] - sizes[1] == sizes[1] - sizes[0]
    assert sizes[2] < 8 * 7


def test_impossible_goal_is_unsolvable(tmp_path):
    from planner.reading.pddl import read_problem
    from planner.solve import solve

    problem = tmp_path / "p.pddl"
    problem.write_text(
        "(define (problem stuck) (:domain suitcase) (:objects a b c - suitcase)"
        " (:init (large a) (green a) (oneof (white-label b) (white-label c)))"
        " (:goal (exists (?x - suitcase) (and (small ?x) (near ?x)))))"
    )
    result = solve(
        read_problem(WORLDS / "suitcase/domain.pddl", problem), engine="pyperplan"
    )
    assert result.status is Status.UNSOLVABLE and result.proven
    assert "no conditional plan exists" in result.message


def test_timeout_is_reported():
    from planner.reading.pddl import read_problem
    from planner.solve import solve

    problem = read_problem(
        BENCH / "ebtcs/ebtcs-30/d.pddl", BENCH / "ebtcs/ebtcs-30/p.pddl"
    )
    # ebtcs-30 is solved in about 0.03 s on an idle machine: a bound far below that
    result = solve(problem, engine="pyperplan", timeout=1e-3)
    assert result.status is Status.TIMEOUT
