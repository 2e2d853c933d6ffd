"""The planner's CLI contract: formats, exit codes, one-line errors, never a traceback."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from executor.cli import main
from tests.planner.cases import BENCH

ROOT = Path(__file__).resolve().parents[2]
SUITCASE = ROOT / "worlds" / "suitcase"


def run_cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_default_plan_is_the_suitcase_scenario(capsys):
    code, out, err = run_cli(capsys, "plan", "--engine", "pyperplan")
    assert code == 0
    assert out.splitlines()[0].startswith("gonear ")
    assert "white-label" in out and "solved in" in err


@pytest.mark.parametrize(
    "fmt, marker", [("lisp", "(:success)"), ("dot", "digraph"), ("tree", "(goal)")]
)
def test_formats(capsys, fmt, marker):
    code, out, _ = run_cli(capsys, "plan", "--engine", "pyperplan", "--format", fmt)
    assert code == 0 and marker in out


def test_json_then_validate(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "plan", "--engine", "pyperplan", "--format", "json")
    doc = json.loads(out)
    assert (
        code == 0
        and doc["status"] == "solved"
        and doc["plan"]["action"].startswith("gonear")
    )
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(out)
    code, out, _ = run_cli(
        capsys,
        "validate",
        str(SUITCASE / "domain.pddl"),
        str(SUITCASE / "problem.pddl"),
        str(plan_file),
    )
    assert code == 0 and out.startswith(
        "valid: the goal is reached in all 4 of 4 worlds"
    )


def test_validate_names_the_first_bad_step(capsys, tmp_path):
    plan_file = tmp_path / "bad.json"
    plan_file.write_text(
        json.dumps(
            {
                "action": "observe c",
                "observes": "white-label c",
                "branches": {"true": None, "false": None},
            }
        )
    )
    code, out, _ = run_cli(
        capsys,
        "validate",
        str(SUITCASE / "domain.pddl"),
        str(SUITCASE / "problem.pddl"),
        str(plan_file),
    )
    assert code == 1
    assert "first bad step: step 0 (observe c): precondition does not hold" in out


def test_malformed_pddl_is_one_line_with_exit_2(capsys, tmp_path):
    bad = tmp_path / "broken.pddl"
    bad.write_text("(define (domain d)\n  (:predicates (p)\n")
    code, out, err = run_cli(capsys, "plan", str(bad), str(SUITCASE / "problem.pddl"))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "broken.pddl" in err and "line 2" in err


def test_unsolvable_exit_3(capsys, tmp_path):
    problem = tmp_path / "p.pddl"
    problem.write_text(
        "(define (problem stuck) (:domain suitcase) (:objects a b c - suitcase)"
        " (:init (large a) (oneof (white-label b) (white-label c)))"
        " (:goal (exists (?x - suitcase) (and (small ?x) (near ?x)))))"
    )
    code, out, err = run_cli(
        capsys,
        "plan",
        str(SUITCASE / "domain.pddl"),
        str(problem),
        "--engine",
        "pyperplan",
        "--format",
        "json",
    )
    assert code == 3 and json.loads(out)["status"] == "unsolvable"
    assert "no conditional plan exists" in err


def test_timeout_exit_4(capsys):
    bench = BENCH / "ebtcs/ebtcs-30"
    code, _, err = run_cli(
        capsys,
        "plan",
        str(bench / "d.pddl"),
        str(bench / "p.pddl"),
        "--timeout",
        "0.001",  # ebtcs-30 is solved in about 0.03 s on an idle machine
        "--engine",
        "pyperplan",
    )
    assert code == 4 and "timeout" in err


def test_unknown_engine_lists_available_ones(capsys):
    code, _, err = run_cli(capsys, "plan", "--engine", "nosuch")
    assert code == 2 and "--engine" in err and "fast-downward" in err


def test_bad_plan_file_is_a_clear_error(capsys, tmp_path):
    plan_file = tmp_path / "x.json"
    plan_file.write_text("{not json")
    code, _, err = run_cli(
        capsys,
        "validate",
        str(SUITCASE / "domain.pddl"),
        str(SUITCASE / "problem.pddl"),
        str(plan_file),
    )
    assert code == 2 and "not JSON" in err


def test_every_command_has_help():
    for argv in (
        ["--help"],
        ["plan", "--help"],
        ["validate", "--help"],
        ["bench", "planner", "--help"],
    ):
        proc = subprocess.run(
            [sys.executable, "-m", "executor.cli", *argv],
            capture_output=True,
            text=True,
            cwd=ROOT,
        )
        assert proc.returncode == 0 and "usage:" in proc.stdout and not proc.stderr
