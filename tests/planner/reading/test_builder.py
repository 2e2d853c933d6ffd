"""The problem built from the S-expressions is the one unified-planning's reader builds."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from planner.grounding.ground import ground
from planner.lazy.up_io import pddl_reader
from planner.reading.builder import build_problem
from planner.reading.pddl import (
    PddlError,
    make_environment,
    normalise_domain,
    normalise_problem,
    read_problem_text,
)

from ..cases import BENCH, WORLDS
from ..test_sensing_effects import CLG_DOMAIN, DOMAIN, problem_text


def _index_pairs() -> list[tuple[Path, Path]]:
    index = BENCH / "INDEX.md"
    if not index.is_file():
        return []
    rows = [
        line.split("|")
        for line in index.read_text().splitlines()
        if line.startswith("| ") and ".pddl" in line
    ]
    return [(BENCH / r[3].strip(), BENCH / r[4].strip()) for r in rows]


SHIPPED = [
    (WORLDS / s / "domain.pddl", WORLDS / s / "problem.pddl")
    for s in ("coffee", "library", "suitcase", "traffic")
] + [(WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem-seed.pddl")]
ALL = _index_pairs()
#: One small pair per family by default (the reader is slow on the large ones).
SAMPLE = [
    pair
    for pair in ALL
    if pair[1].parent.name
    in {"blocks2", "clog5", "colorballs-02-2", "doors5", "ebtcs-10", "elog5"}
    or pair[1].parent.name in {"localize3", "medpks010", "RockSample4-2", "unix1"}
    or pair[1].name in {"p1.pddl", "n05-clg.pddl"}
    or (pair[1].parent.name == "wumpus05")
]


def _both(domain_text: str, problem_text: str):  # type: ignore[no-untyped-def]
    env = make_environment()
    domain, _ = normalise_domain(domain_text)
    problem, _ = normalise_problem(problem_text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        built = build_problem(domain, problem, env)
        read = pddl_reader()(environment=env).parse_problem_string(domain, problem)
    return built, read


def _same(domain_text: str, problem_text: str) -> None:
    built, read = _both(domain_text, problem_text)
    assert built is not None, "the builder declined the text"
    assert type(built) is type(read)
    assert str(built) == str(read)
    a, b = ground(built), ground(read)
    for field in ("atoms", "actions", "goal", "init", "hidden", "oneof", "disjunctions"):
        assert getattr(a, field) == getattr(b, field), field


@pytest.mark.parametrize(
    ("domain", "problem"), SHIPPED + SAMPLE, ids=lambda p: f"{p.parent.name}/{p.name}"
)
def test_the_built_problem_is_the_readers(domain: Path, problem: Path) -> None:
    _same(domain.read_text(), problem.read_text())


@pytest.mark.slow
@pytest.mark.parametrize(("domain", "problem"), ALL, ids=lambda p: str(p))
def test_every_shared_pair_is_built_as_the_reader_builds_it(domain, problem) -> None:
    _same(domain.read_text(), problem.read_text())


def test_the_sample_covers_every_family() -> None:
    if not ALL:
        pytest.skip("no shared benchmark set")
    families = {d.relative_to(BENCH).parts[0] for d, _ in ALL}
    assert families == {d.relative_to(BENCH).parts[0] for d, _ in SAMPLE}


@pytest.mark.parametrize("clg", [False, True])
def test_sensing_with_effects_and_forall_when_effects(clg: bool) -> None:
    _same(CLG_DOMAIN if clg else DOMAIN, problem_text(3, clg))


QUANTIFIED = """(define (domain q)
  (:requirements :strips :typing :equality :existential-preconditions
   :universal-preconditions :disjunctive-preconditions :contingent)
  (:types room thing - object box - thing)
  (:constants hall - room)
  (:predicates (in ?t - thing ?r - room) (open ?b - box) (seen) (lit ?r - room))
  (:action look
    :parameters (?r - room)
    :precondition (and (or (lit ?r) (= ?r hall))
                       (exists (?b - box) (and (in ?b ?r) (not (open ?b))))
                       (imply (seen) (forall (?t - thing) (not (in ?t hall)))))
    :effect (and (seen) (when (lit ?r) (and (lit hall) (not (seen)))))
    :observe (and (lit ?r) (seen))))
"""
QUANTIFIED_PROBLEM = """(define (problem q1) (:domain q)
  (:objects kitchen - room b1 b2 - box t1 - thing)
  (:init (and (in b1 kitchen) (in b2 hall) (open b2) (not (seen))
              (oneof (lit kitchen) (lit hall)) (or (open b1) (seen)) (unknown (in t1 hall))))
  (:goal (and (seen) (not (open b1)))))
"""


def test_quantifiers_equality_implication_and_constraints() -> None:
    _same(QUANTIFIED, QUANTIFIED_PROBLEM)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("(:predicates", "(:functions (cost) - number)\n  (:predicates"),  # numeric
        (":observe (and (lit ?r) (seen))", ":observe (and (lit ?r) (seen))\n :cost 1"),
        ("(seen) (when", "(increase (cost) 1) (seen) (when"),
        ("(:constants hall - room)", "(:constants 9hall - room)"),  # not a name
        ("(:types room thing - object box - thing)", "(:types room thing box - (either a b))"),
    ],
)
def test_what_it_does_not_read_goes_to_the_reader(old: str, new: str) -> None:
    domain = QUANTIFIED.replace(old, new)
    assert domain != QUANTIFIED
    assert _built(domain, QUANTIFIED_PROBLEM) is None


def _built(domain: str, problem: str):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_problem(domain, problem, make_environment())


@pytest.mark.parametrize(
    ("problem", "message"),
    [
        (QUANTIFIED_PROBLEM.replace("(in b2 hall)", "(in b9 hall)"), "b9"),
        (QUANTIFIED_PROBLEM.replace("(open b2)", "(opened b2)"), "opened"),
        (QUANTIFIED_PROBLEM.replace("(in b1 kitchen)", "(in kitchen b1)"), "not well-formed"),
    ],
)
def test_a_defect_is_still_the_readers_error(problem: str, message: str) -> None:
    assert _built(QUANTIFIED, problem) is None
    with pytest.raises(PddlError, match=f"^<problem>: .*{message}"):
        read_problem_text(QUANTIFIED, problem)
