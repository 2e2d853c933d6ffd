"""The planner CLI's hard edges: one line, the right file, a distinct exit code."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import planner
from executor.cli import main
from tests.planner.test_edges import DOMAIN, PROBLEM

ROOT = Path(__file__).resolve().parents[2]
SUITCASE = ROOT / "worlds" / "suitcase"


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def lamp(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    return tmp_path


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "0"])
def test_a_timeout_that_is_no_number_of_seconds_is_refused(capsys, value):
    code, out, err = run_cli(capsys, "plan", "--timeout", value)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "argument --timeout: " in err


@pytest.mark.parametrize("value", ["-1", "0"])
def test_validate_refuses_to_check_no_world(capsys, tmp_path, value):
    plan = tmp_path / "plan.json"
    plan.write_text('{"action": "open c1", "next": null}')
    code, out, err = run_cli(
        capsys,
        "validate",
        SUITCASE / "domain.pddl",
        SUITCASE / "problem.pddl",
        plan,
        "--max-worlds",
        value,
    )
    assert code == 2 and out == ""
    assert err.count("\n") == 1
    assert f"argument --max-worlds: must be in 1..1048576, got {value}" in err


def test_validate_on_a_binary_plan_file_is_one_line(capsys, tmp_path):
    plan = tmp_path / "plan.bin"
    plan.write_bytes(bytes(range(256)))
    code, _, err = run_cli(
        capsys, "validate", SUITCASE / "domain.pddl", SUITCASE / "problem.pddl", plan
    )
    assert code == 2
    assert err.startswith(f"anchorplan: error: {plan}: is not a text file")


def test_a_problem_defect_names_the_problem_file_and_line(capsys, lamp):
    (lamp / "p.pddl").write_text(PROBLEM.replace("kitchen - room", "kitchen - place"))
    code, _, err = run_cli(capsys, "plan", lamp / "d.pddl", lamp / "p.pddl")
    assert code == 2
    assert err.startswith(f"anchorplan: error: {lamp / 'p.pddl'}: line 3: ")
    assert err.count("\n") == 1


def test_another_domain_name_is_one_warning_line_and_the_plan(lamp):
    (lamp / "p.pddl").write_text(PROBLEM.replace("(:domain lamp)", "(:domain lamps)"))
    # A process of its own: pytest records warnings instead of printing them.
    done = subprocess.run(
        [sys.executable, "-m", "executor.cli", "plan", lamp / "d.pddl", lamp / "p.pddl"]
        + ["--engine", "pyperplan"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0 and done.stdout.startswith("switch kitchen")
    assert done.stderr.splitlines()[0] == (
        f"anchorplan: warning: {lamp / 'p.pddl'}: the problem is for domain 'lamps', "
        "the domain file defines 'lamp'"
    )


def test_pyperplan_limitation_is_exit_2_in_one_line(capsys, lamp):
    (lamp / "d.pddl").write_text(
        DOMAIN.replace(":typing)", ":typing :negative-preconditions)").replace(
            ":precondition (in ?r)", ":precondition (and (in ?r) (not (lit ?r)))"
        )
    )
    code, _, err = run_cli(
        capsys, "plan", lamp / "d.pddl", lamp / "p.pddl", "--engine", "pyperplan"
    )
    assert code == 2
    assert err == (
        "anchorplan: error: pyperplan does not support negative preconditions "
        "(action switch kitchen): use --engine fast-downward\n"
    )


def test_a_1100_step_json_plan_is_read_and_validated(capsys, tmp_path):
    rooms = 1100
    objects = " ".join(f"r{i}" for i in range(1, rooms + 1))
    links = " ".join(f"(next r{i} r{i + 1})" for i in range(1, rooms))
    domain = """(define (domain corridor)
      (:requirements :strips :typing)
      (:types room)
      (:predicates (at ?r - room) (next ?a ?b - room))
      (:action move :parameters (?a ?b - room)
        :precondition (and (at ?a) (next ?a ?b))
        :effect (and (not (at ?a)) (at ?b))))"""
    problem = f"""(define (problem corridor-{rooms}) (:domain corridor)
      (:objects {objects} - room)
      (:init (at r1) {links})
      (:goal (at r{rooms})))"""
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    node = None
    for i in range(rooms - 1, 0, -1):
        node = planner.ActionNode(f"move r{i} r{i + 1}", node)
    (tmp_path / "plan.json").write_text(planner.json_text(planner.node_to_json(node)))
    code, out, err = run_cli(
        capsys,
        "validate",
        tmp_path / "d.pddl",
        tmp_path / "p.pddl",
        tmp_path / "plan.json",
    )
    assert code == 0 and out.startswith("valid"), err
