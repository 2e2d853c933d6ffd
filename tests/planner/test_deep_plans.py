"""Plans thousands of steps deep: planned, validated, written and read back in every form.

The corridor: ``cells`` cells in a row, a walk from each to the next, and every
``gate_every`` cells a gate with two passages of which one is open (``oneof``), told by
``look``. Its plan is one step per cell and a sensing step per gate: 5 000 steps deep, more
than Python's recursion limit of 1 000 frames in every form, the UP plan and the search.
"""

from __future__ import annotations

import pytest

from planner import (
    FORMATS,
    ActionNode,
    SenseNode,
    Status,
    json_text,
    node_to_json,
    plan_from_document,
    plan_stats,
    read_problem_text,
    solve,
    to_dot,
    to_lisp,
    to_tree,
    validate,
)
from planner.formats.tree import MAX_LEVELS
from planner.plan import FAIL, iter_nodes
from planner.up.plans import to_contingent_plan

DOMAIN = """(define (domain corridor)
  (:requirements :strips :typing :contingent)
  (:types cell)
  (:predicates (at ?c - cell) (next ?c ?d - cell) (gate ?c ?d - cell)
               (open-a ?c - cell) (open-b ?c - cell))
  (:action walk
    :parameters (?c ?d - cell)
    :precondition (and (at ?c) (next ?c ?d))
    :effect (and (not (at ?c)) (at ?d)))
  (:action look
    :parameters (?c - cell)
    :precondition (at ?c)
    :observe (open-a ?c))
  (:action cross-a
    :parameters (?c ?d - cell)
    :precondition (and (at ?c) (gate ?c ?d) (open-a ?c))
    :effect (and (not (at ?c)) (at ?d)))
  (:action cross-b
    :parameters (?c ?d - cell)
    :precondition (and (at ?c) (gate ?c ?d) (open-b ?c))
    :effect (and (not (at ?c)) (at ?d))))
"""

WRITERS = {
    "json": lambda plan: json_text({"status": "solved", "plan": node_to_json(plan)}),
    "lisp": to_lisp,
    "tree": to_tree,
    "dot": to_dot,
}


def corridor(cells: int, gate_every: int) -> str:
    """Return the problem text of a corridor of ``cells`` cells (see the module docstring)."""
    links, gates = [], []
    for i in range(cells):
        if i % gate_every == gate_every - 1:
            links.append(f"(gate c{i} c{i + 1})")
            gates.append(f"(oneof (open-a c{i}) (open-b c{i}))")
        else:
            links.append(f"(next c{i} c{i + 1})")
    names = " ".join(f"c{i}" for i in range(cells + 1))
    return (
        f"(define (problem corridor-{cells})\n  (:domain corridor)\n"
        f"  (:objects {names} - cell)\n"
        f"  (:init (at c0) {' '.join(links)} {' '.join(gates)})\n"
        f"  (:goal (at c{cells})))\n"
    )


def sensing_chain(length: int):
    """Return a plan of ``length`` nested sensing steps, a fail leaf on every other one."""
    node = None
    for i in reversed(range(length)):
        stop = FAIL if i % 2 else None
        node = SenseNode(
            f"look c{i}",
            (f"open-a c{i}",),
            (((True,), ActionNode(f"cross-a c{i} c{i + 1}", node)), ((False,), stop)),
        )
    return node


def test_every_form_is_tested():
    assert set(WRITERS) == set(FORMATS)


@pytest.fixture(scope="module")
def deep_result():
    problem = read_problem_text(DOMAIN, corridor(5000, 2500))
    return problem, solve(problem, timeout=120)


def test_a_plan_5000_steps_deep_is_planned_and_valid(deep_result):
    _, result = deep_result
    assert result.status is Status.SOLVED, result.message
    assert result.depth == 5002 and result.sensing == 2 and result.worlds == 4
    report = validate(result.task, result.plan)
    assert report.valid and report.cross_check == "all" and report.reached == 4


@pytest.mark.parametrize("form", sorted(WRITERS))
def test_a_plan_5000_steps_deep_reads_back_from_every_form(deep_result, form):
    _, result = deep_result
    text = WRITERS[form](result.plan)
    back = plan_from_document(text)
    assert WRITERS[form](back) == text
    assert plan_stats(back) == plan_stats(result.plan)
    assert validate(result.task, back).valid


def test_a_plan_5000_steps_deep_becomes_one_up_node_per_plan_node(deep_result):
    problem, result = deep_result
    plan = to_contingent_plan(result.plan, problem)
    count, node = 0, plan.root_node
    while node is not None:  # the first path, to the end
        count += 1
        node = node.children[0][1] if node.children else None
    assert count == result.depth


@pytest.mark.parametrize("form", sorted(WRITERS))
def test_5000_nested_sensing_steps_read_back_from_every_form(form):
    plan = sensing_chain(5000)
    text = WRITERS[form](plan)
    back = plan_from_document(text)
    assert WRITERS[form](back) == text
    assert plan_stats(back) == plan_stats(plan)
    assert max(map(len, text.split("\n"))) < 200 or form in ("json", "lisp")
    assert (
        len(text) < 400 * plan_stats(plan).nodes
    )  # as long as the plan, not its square


def test_the_tree_goes_on_in_sections_past_its_deepest_indentation():
    text = to_tree(sensing_chain(3 * MAX_LEVELS))
    lines = text.split("\n")
    sections = [line for line in lines if line.startswith("@")]
    assert len(sections) == 2  # the tree, then two sections of MAX_LEVELS + 1 levels
    assert max(len(line) - len(line.lstrip()) for line in lines) == 4 * (MAX_LEVELS + 1)
    assert lines[lines.index(sections[0]) - 1] == ""


def test_a_shared_node_too_deep_for_the_tree_is_written_once():
    tail = ActionNode("pick c", None)
    node = SenseNode("look x", ("p x",), (((True,), tail), ((False,), tail)))
    for i in range(MAX_LEVELS + 2):
        node = SenseNode(f"look c{i}", ("p x",), (((True,), node), ((False,), None)))
    text = to_tree(node)
    assert text.count("pick c") == 1
    back = plan_from_document(text)
    shared = [n for n in iter_nodes(back) if n.action == "look x"]
    assert shared[0].branches[0][1] is shared[0].branches[1][1]


def test_the_up_engine_solves_the_deep_corridor(deep_result):
    from unified_planning.engines import PlanGenerationResultStatus
    from unified_planning.shortcuts import OneshotPlanner

    problem, _ = deep_result
    with OneshotPlanner(name="anchorplan") as engine:
        answer = engine.solve(problem)
    assert answer.status is PlanGenerationResultStatus.SOLVED_SATISFICING
    assert answer.plan.root_node.action_instance.action.name == "walk"


@pytest.mark.parametrize("form", sorted(WRITERS))
def test_the_cli_writes_a_deep_plan_in_every_form_and_validates_it(
    capsys, tmp_path, form
):
    from executor.cli import main

    domain, problem = tmp_path / "d.pddl", tmp_path / "p.pddl"
    domain.write_text(DOMAIN)
    problem.write_text(corridor(1500, 500))
    assert main(["plan", "--format", form, str(domain), str(problem)]) == 0
    plan_file = tmp_path / f"plan.{form}"
    plan_file.write_text(capsys.readouterr().out)
    assert main(["validate", str(domain), str(problem), str(plan_file)]) == 0
    assert capsys.readouterr().out.startswith(
        "valid: the goal is reached in all 8 of 8 worlds"
    )
