"""Factored beliefs: exact against explicit sets of states, and small however many worlds."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from unified_planning.model import ContingentProblem
from unified_planning.model.action import SensingAction
from unified_planning.shortcuts import (
    And,
    BoolType,
    Fluent,
    InstantaneousAction,
    Not,
    Object,
    Or,
    UserType,
)

from planner.belief.factored import Belief, Factor, initial_belief, initial_worlds
from planner.belief.progression import progress, split
from planner.belief.queries import known, known_applicable, satisfying
from planner.grounding.ground import ground
from planner.plan import ActionNode, SenseNode
from planner.reading.pddl import read_problem
from planner.validation.belief_check import BeliefChecker
from planner.validation.validate import validate

from ..cases import BENCH, WORLDS


def pinger(n: int = 3):
    """Cells with a hidden treasure (``oneof``) and unknown rumours; ``ping`` beeps by
    conditional effects on both, so factors merge; ``listen`` senses the beep."""
    cell = UserType("cell")
    at = Fluent("at", BoolType(), c=cell)
    treasure = Fluent("treasure", BoolType(), c=cell)
    rumour = Fluent("rumour", BoolType(), c=cell)
    beep = Fluent("beep", BoolType())
    dug = Fluent("dug", BoolType())
    cells = [Object(f"c{i}", cell) for i in range(n)]
    problem = ContingentProblem("pinger")
    for f in (at, treasure, rumour, beep, dug):
        problem.add_fluent(f, default_initial_value=False)
    problem.add_objects(cells)
    go = InstantaneousAction("go", a=cell, b=cell)
    go.add_precondition(at(go.a))
    go.add_effect(at(go.a), False)
    go.add_effect(at(go.b), True)
    go.add_effect(beep, False)
    ping = InstantaneousAction("ping", c=cell)
    ping.add_precondition(at(ping.c))
    ping.add_effect(beep, True, treasure(ping.c))
    ping.add_effect(beep, False, And(rumour(ping.c), Not(treasure(ping.c))))
    ping.add_effect(rumour(ping.c), False, treasure(ping.c))
    listen = SensingAction("listen")
    listen.add_observed_fluent(beep())
    look = SensingAction("look", c=cell)
    look.add_precondition(at(look.c))
    look.add_observed_fluent(rumour(look.c))
    dig = InstantaneousAction("dig", c=cell)
    dig.add_precondition(Or(treasure(dig.c), And(at(dig.c), rumour(dig.c))))
    dig.add_effect(dug, True)
    problem.add_actions([go, ping, listen, look, dig])
    problem.set_initial_value(at(cells[0]), True)
    problem.add_oneof_initial_constraint([treasure(c) for c in cells])
    for c in cells[1:]:
        problem.add_unknown_initial_constraint(rumour(c))
    problem.add_goal(dug)
    return problem


TASKS = {
    "pinger": ground(pinger()),
    "suitcase": ground(
        read_problem(WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl")
    ),
}


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.sampled_from(sorted(TASKS)), st.lists(st.integers(0, 10_000), max_size=12))
def test_factored_operations_match_the_explicit_set(name, choices):
    task = TASKS[name]
    belief = initial_belief(task)
    states = set(initial_worlds(task))
    for choice in choices:
        assert set(belief) == states and belief.count == len(states)
        for f in (task.goal, *(a.pre for a in task.actions)):
            assert known(belief, f) == all(fm_test(f)(s) for s in states)
            assert satisfying(belief, f) == sum(fm_test(f)(s) for s in states)
        action = task.actions[choice % len(task.actions)]
        if not known_applicable(action, belief):
            continue
        if action.is_sensing:
            parts = split(action, belief)
            key = sorted(parts)[choice % len(parts)]
            belief = parts[key]
            states = {
                s
                for s in states
                if tuple(bool(s >> a & 1) for a in action.observes) == key
            }
        else:
            belief = progress(action, belief)
            states = {action.apply(s) for s in states}
    assert set(belief) == states


def fm_test(f):
    from planner.formula import compile_test

    return compile_test(f)


@st.composite
def plans(draw, task, depth=5):
    """A random plan over ``task``'s actions: sensing nodes get a random set of branches."""
    if depth == 0 or draw(st.integers(0, 5)) == 0:
        return None
    action = task.actions[draw(st.integers(0, len(task.actions) - 1))]
    if not action.is_sensing:
        return ActionNode(action.label, draw(plans(task, depth - 1)))
    keys = [(True,), (False,)]
    kept = draw(st.sets(st.sampled_from(keys), min_size=1))
    return SenseNode(
        action.label,
        tuple(task.atom_label(a) for a in action.observes),
        tuple((k, draw(plans(task, depth - 1))) for k in sorted(kept, reverse=True)),
    )


@settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(st.data())
def test_belief_level_validation_agrees_with_every_world(data):
    name = data.draw(st.sampled_from(sorted(TASKS)))
    task = TASKS[name]
    plan = data.draw(plans(task))
    report = validate(task, plan)
    assert report.cross_check == "all"
    assert (report.belief_failure is None) == (not report.failures)


def test_planner_plans_pass_the_belief_check_on_pinger():
    from planner.solve import Status, solve

    result = solve(pinger(), timeout=60)  # conditional effects: not pyperplan
    assert result.status is Status.SOLVED, result.message
    report = validate(result.task, result.plan)
    assert report.valid and report.cross_check == "all"


def test_ctp_p100_has_2_to_the_100_worlds_in_200_values():
    task = ground(
        read_problem(BENCH / "ctp/domain.pddl", BENCH / "ctp/chain/p100.pddl")
    )
    belief = initial_belief(task)
    assert belief.count == 2**100
    assert len(belief.factors) == 100
    assert sum(len(f.values) for f in belief.factors) == 200
    sense = task.actions[task.by_label["edge-obs v0 e0"]]
    parts = split(sense, belief)
    assert [p.count for p in parts.values()] == [2**99, 2**99]
    closed = parts[(False,)]  # e0 closed: e1 open, known
    move = task.actions[task.by_label["move-along v0 v1 e1"]]
    assert known_applicable(move, closed)
    assert not known_applicable(
        task.actions[task.by_label["move-along v0 v1 e0"]], closed
    )
    after = progress(move, closed)
    assert after.count == 2**99 and not known(after, task.goal)
    assert belief.first() in belief and belief.last() in belief


def doors_like(columns: int, rows: int):
    """A grid walk: in each column one of ``rows`` doors is open (``oneof``)."""
    lines = ["(define (problem grid) (:domain doors) (:objects"]
    lines += [f"  c{c} - col" for c in range(columns + 1)]
    lines += [f"  r{r} - row" for r in range(rows)]
    lines += [") (:init (at-col c0)"]
    lines += [f"  (next c{c} c{c + 1})" for c in range(columns)]
    for c in range(1, columns + 1):
        lines.append(
            "  (oneof " + " ".join(f"(open c{c} r{r})" for r in range(rows)) + ")"
        )
    lines.append(f") (:goal (at-col c{columns})))")
    return "\n".join(lines)


DOORS_DOMAIN = """(define (domain doors) (:requirements :typing)
  (:types col row)
  (:predicates (at-col ?c - col) (next ?a ?b - col) (open ?c - col ?r - row))
  (:action sense :parameters (?a ?b - col ?r - row)
    :precondition (and (at-col ?a) (next ?a ?b)) :observe (open ?b ?r))
  (:action pass :parameters (?a ?b - col ?r - row)
    :precondition (and (at-col ?a) (next ?a ?b) (open ?b ?r))
    :effect (and (not (at-col ?a)) (at-col ?b))))
"""


def test_a_doors_grid_with_2_to_the_100_worlds_is_tracked_exactly(tmp_path):
    (tmp_path / "d.pddl").write_text(DOORS_DOMAIN)
    (tmp_path / "p.pddl").write_text(doors_like(20, 32))
    task = ground(read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl"))
    belief = initial_belief(task)
    assert belief.count == 32**20 == 2**100
    sense = task.actions[task.by_label["sense c0 c1 r7"]]
    parts = split(sense, belief)
    assert parts[(True,)].count == 2**95 and parts[(False,)].count == 31 * 2**95
    through = progress(task.actions[task.by_label["pass c0 c1 r7"]], parts[(True,)])
    assert through.count == 2**95
    # Sensing each door of each column in turn is valid, checked at the belief level
    # in time linear in the plan (the shared rest of the plan is checked once per column).
    checker = BeliefChecker(task)
    plan = _sweep(20, 32)
    assert checker.check(plan, belief) is None
    report = validate(task, plan, max_worlds=128)
    assert report.valid and report.cross_check == "sample" and report.checked == 128


def _sweep(columns: int, rows: int):
    """Sense the doors of each column in turn and pass the first open one."""
    after = None
    for c in range(columns, 0, -1):
        node = ActionNode(f"pass c{c - 1} c{c} r{rows - 1}", after)
        for r in range(rows - 2, -1, -1):
            node = SenseNode(
                f"sense c{c - 1} c{c} r{r}",
                (f"open c{c} r{r}",),
                (
                    ((True,), ActionNode(f"pass c{c - 1} c{c} r{r}", after)),
                    ((False,), node),
                ),
            )
        after = node
    return after


def test_factor_invariants_are_checked():
    with pytest.raises(ValueError, match="outside"):
        Factor(0b01, frozenset({0b10}))
    with pytest.raises(ValueError, match="at least one"):
        Factor(0b01, frozenset())
    with pytest.raises(ValueError, match="overlap"):
        Belief(
            0, (Factor(0b11, frozenset({0b01, 0b10})), Factor(0b01, frozenset({0, 1})))
        )
    with pytest.raises(ValueError, match="known part"):
        Belief(0b01, (Factor(0b01, frozenset({0, 1})),))


def test_make_moves_constant_atoms_to_the_known_part():
    belief = Belief.make(0b100, [Factor(0b011, frozenset({0b010, 0b011}))])
    assert belief.known == 0b110 and belief.factors == (
        Factor(0b001, frozenset({0, 1})),
    )
    assert set(belief) == {0b110, 0b111}
