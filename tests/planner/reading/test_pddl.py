from pathlib import Path

import pytest

from planner.reading.pddl import (
    PddlError,
    normalise_domain,
    normalise_problem,
    read_problem,
)
from planner.sexpr import SExprError, parse_all

from ..cases import BENCH, WORLDS


def test_clg_domain_is_rewritten_in_memory_only():
    path = BENCH / "ebtcs/ebtcs-10/d.pddl"
    before = path.read_text()
    text, changed = normalise_domain(before)
    assert changed
    assert ":contingent" in text and ":parameters ()" not in before
    assert path.read_text() == before


def test_hidden_forms_are_dropped_from_problems():
    text, changed = normalise_problem((BENCH / "localize/localize3/p.pddl").read_text())
    assert changed and ":hidden" not in text and "(:init" in text


def test_reader_dialect_text_is_left_alone():
    text = (WORLDS / "suitcase/domain.pddl").read_text()
    assert normalise_domain(text) == (text, False)


def test_actions_without_parameters_get_them():
    text, changed = normalise_domain((BENCH / "localize/localize3/d.pddl").read_text())
    assert changed
    actions = [
        e for e in parse_all(text)[0] if isinstance(e, list) and e[0] == ":action"
    ]
    assert all(":parameters" in a for a in actions)


@pytest.mark.parametrize(
    "domain, problem",
    [
        ("ctp/domain.pddl", "ctp/chain/p2.pddl"),
        ("medpks/medpks010/d.pddl", "medpks/medpks010/p.pddl"),
        ("doors-prp/domain-clg.pddl", "doors-prp/problems/n05-clg.pddl"),
    ],
)
def test_benchmark_files_parse_as_distributed(domain, problem):
    parsed = read_problem(BENCH / domain, BENCH / problem)
    assert parsed.actions


def test_unbalanced_parentheses_name_file_and_line(tmp_path: Path):
    bad = tmp_path / "bad.pddl"
    bad.write_text("(define (domain d)\n  (:predicates (p)\n")
    with pytest.raises(PddlError) as info:
        read_problem(bad, WORLDS / "suitcase/problem.pddl")
    assert str(bad) in str(info.value) and "line 2" in str(info.value)


def test_reader_errors_name_the_file(tmp_path: Path):
    bad = tmp_path / "p.pddl"
    bad.write_text("(define (problem x) (:domain suitcase) (:objects a - nosuchtype))")
    with pytest.raises(PddlError) as info:
        read_problem(WORLDS / "suitcase/domain.pddl", bad)
    assert "p.pddl" in str(info.value) or "domain.pddl" in str(info.value)


def test_missing_file_is_a_pddl_error(tmp_path: Path):
    with pytest.raises(PddlError, match="nope.pddl"):
        read_problem(tmp_path / "nope.pddl", tmp_path / "nope.pddl")


def test_sexpr_error_reports_the_line():
    with pytest.raises(SExprError) as info:
        parse_all("(a\n b))")
    assert info.value.line == 2
