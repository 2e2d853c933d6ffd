"""``anchorplan plan --allow-fail`` and ``validate`` on a plan with ``(:fail)`` leaves."""

from pathlib import Path

from executor.cli import main

SUITCASE = Path(__file__).resolve().parents[2] / "worlds" / "suitcase"
FILES = (str(SUITCASE / "domain.pddl"), str(SUITCASE / "problem-seed.pddl"))


def test_allow_fail_plans_the_seed_formulation_and_validate_accepts_it(
    capsys, tmp_path
):
    code = main(["plan", *FILES, "--engine", "pyperplan", "--allow-fail"])
    out = capsys.readouterr()
    assert code == 0 and "(fail)" in out.out
    assert "8 worlds, 2 of them end in (:fail)" in out.err
    code = main(
        ["plan", *FILES, "--engine", "pyperplan", "--allow-fail", "--format", "json"]
    )
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(capsys.readouterr().out)
    assert code == 0
    assert main(["validate", *FILES, str(plan_file)]) == 0
    assert capsys.readouterr().out.startswith(
        "valid: of all 8 of 8 worlds, 6 reach the goal and 2 end in (:fail)"
    )


def test_without_allow_fail_the_seed_formulation_has_no_plan(capsys):
    assert main(["plan", *FILES, "--engine", "pyperplan"]) == 3
    assert "no conditional plan exists" in capsys.readouterr().err


def test_validate_reads_the_seed_papers_lisp_form(capsys, tmp_path):
    code = main(
        ["plan", *FILES, "--engine", "pyperplan", "--allow-fail", "--format", "lisp"]
    )
    plan_file = tmp_path / "plan.lisp"
    plan_file.write_text(capsys.readouterr().out)
    assert code == 0 and "(:fail)" in plan_file.read_text()
    assert main(["validate", *FILES, str(plan_file)]) == 0
    assert "2 end in (:fail)" in capsys.readouterr().out
