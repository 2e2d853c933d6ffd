"""A problem outside the planner's kinds: exit 2, one line naming the feature."""

from executor.cli import main

DOMAIN = """(define (domain fuel)
  (:requirements :strips :typing :numeric-fluents)
  (:types place)
  (:predicates (at ?p - place))
  (:functions (fuel) - number)
  (:action go
    :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (> (fuel) 0))
    :effect (and (at ?b) (not (at ?a)) (decrease (fuel) 1))))
"""
PROBLEM = """(define (problem fuel-1)
  (:domain fuel)
  (:objects x y - place)
  (:init (at x) (= (fuel) 3))
  (:goal (at y)))
"""


def test_numeric_fluents_exit_2_naming_the_fluent(capsys, tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM)
    code = main(["plan", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "fluent fuel is not Boolean" in err
