"""The in-process breadth-first search tried before the classical engine."""

from __future__ import annotations

import pytest

from planner import to_lisp
from planner.belief.factored import initial_worlds
from planner.classical.engines import CallStatus, Query
from planner.classical.in_process import GIVE_UP_AFTER, Budget, FirstSearch
from planner.classical.script import ScriptedEngine, breadth_first, from_table
from planner.reading.pddl import read_problem
from planner.solve import Status, solve
from planner.validation.validate import validate

from ..cases import BENCH, WORLDS
from .test_script import corridor  # noqa: F401  (a fixture)


def assert_reaches_goal(task, world: int, plan: tuple[int, ...]) -> None:  # type: ignore[no-untyped-def]
    """Assert that ``plan`` applies step by step from ``world`` and ends in the goal."""
    state = world
    for index in plan:
        action = task.actions[index]
        assert not action.is_sensing and action.test(state)
        state = action.apply(state)
    assert task.goal_test(state)


def never() -> ScriptedEngine:
    """Return an engine that proves every query unsolvable (and records them)."""
    return ScriptedEngine(from_table({}))


def test_it_finds_shortest_plans_without_calling_the_engine(corridor) -> None:  # noqa: F811
    engine = never()
    first = FirstSearch(corridor, engine)
    worlds = list(initial_worlds(corridor))
    results = first.solve([Query(w) for w in worlds], timeout=10.0)
    shortest = breadth_first(corridor)
    for world, result in zip(worlds, results, strict=True):
        assert result.status is CallStatus.SOLVED
        assert len(result.plan) == len(shortest(Query(world)).plan)
        assert_reaches_goal(corridor, world, result.plan)
    assert engine.calls == 0 and first.searched == len(worlds)


def test_it_proves_unsolvable_by_exhausting_the_states(corridor) -> None:  # noqa: F811
    unreachable = ("not", ("atom", 0)) if corridor.init & 1 else ("atom", 0)
    first = FirstSearch(corridor, never())
    [result] = first.solve([Query(corridor.init, ("and", ()))], timeout=10.0)
    assert result.status is CallStatus.SOLVED and result.plan == ()
    # An atom no action changes cannot be made to flip: proven, not handed on.
    static = next(
        i
        for i in range(len(corridor.atoms))
        if not any((a.add | a.delete) >> i & 1 for a in corridor.actions)
        and not any(c[1] >> i & 1 or c[2] >> i & 1 for a in corridor.actions for c in a.conditional)
    ) if unreachable else 0
    goal = ("not", ("atom", static)) if corridor.init >> static & 1 else ("atom", static)
    [proof] = first.solve([Query(corridor.init, goal)], timeout=10.0)
    assert proof.status is CallStatus.UNSOLVABLE and first.handed_on == 0


def test_past_the_budget_a_query_goes_to_the_engine_and_then_every_query_does(
    corridor,  # noqa: F811
) -> None:
    engine = never()
    first = FirstSearch(corridor, engine, Budget(tests=1, greedy=0))
    worlds = [w for w in initial_worlds(corridor) if not corridor.goal_test(w)]
    queries = [Query(w) for w in worlds] * GIVE_UP_AFTER
    results = first.solve(queries, timeout=10.0)
    assert [r.status for r in results] == [CallStatus.UNSOLVABLE] * len(queries)
    assert engine.asked == queries and first.searched == 0
    assert not first.active  # it gave up on this task: no more budget spent here
    first.solve([Query(worlds[0])], timeout=10.0)
    assert engine.calls == len(queries) + 1


def test_a_budget_below_one_is_refused() -> None:
    with pytest.raises(ValueError, match="at least 1"):
        Budget(tests=0)


def test_the_seed_suitcase_problem_keeps_the_seeds_plan() -> None:
    read = read_problem(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem-seed.pddl"
    )
    first = solve(read, allow_fail=True)
    assert first.status is Status.SOLVED and first.searched > 0
    assert first.classical_calls == 0
    assert to_lisp(first.plan) == to_lisp(solve(read, allow_fail=True, in_process=False).plan)


@pytest.mark.skipif(not (BENCH / "doors").is_dir(), reason="no shared benchmark set")
def test_doors7_is_planned_without_an_engine_call_and_is_valid() -> None:
    read = read_problem(BENCH / "doors/doors7/d.pddl", BENCH / "doors/doors7/p.pddl")
    result = solve(read)
    assert result.status is Status.SOLVED and result.classical_calls == 0
    assert result.searched > 0 and validate(result.task, result.plan).valid


LINE_DOMAIN = """(define (domain line) (:requirements :strips :typing)
  (:types cell) (:constants c0 c1 c2 - cell)
  (:predicates (at ?c - cell) (adj ?a ?b - cell) (p) (done))
  (:action move :parameters (?a ?b - cell) :precondition (and (adj ?a ?b) (at ?a))
    :effect (and (not (at ?a)) (at ?b)))
  (:action look :parameters () :precondition (at c2) :observe (p))
  (:action yes :parameters () :precondition (and (p) (at c2)) :effect (done))
  (:action no :parameters () :precondition (and (not (p)) (at c2)) :effect (done)))"""
LINE_PROBLEM = """(define (problem l) (:domain line)
  (:init (at c0) (adj c0 c1) (adj c1 c2) (unknown (p))) (:goal (done)))"""


def test_the_way_to_a_sensing_position_is_found_in_the_belief(tmp_path) -> None:
    from planner.belief.factored import initial_belief
    from planner.grounding.ground import ground
    from planner.search.sensing import SensingChoice

    (tmp_path / "d.pddl").write_text(LINE_DOMAIN)
    (tmp_path / "p.pddl").write_text(LINE_PROBLEM)
    task = ground(read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl"))
    p = 1 << task.atoms.index(("p", ()))
    way = SensingChoice(task).way_to(initial_belief(task), p)
    assert way is not None and [a.label for a in way] == ["move c0 c1", "move c1 c2"]
    result = solve(read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl"))
    assert result.status is Status.SOLVED and result.classical_calls == 0
    assert validate(result.task, result.plan).valid


@pytest.mark.skipif(not (BENCH / "wumpus").is_dir(), reason="no shared benchmark set")
def test_wumpus05_is_planned_in_process_with_the_other_tie_break() -> None:
    read = read_problem(BENCH / "wumpus/wumpus05/d.pddl", BENCH / "wumpus/wumpus05/p.pddl")
    result = solve(read)
    assert result.status is Status.SOLVED and result.classical_calls == 0
    assert validate(result.task, result.plan).valid


def test_a_remembered_failure_keeps_its_step_for_every_root(corridor) -> None:  # noqa: F811
    from planner.belief.factored import initial_belief
    from planner.belief.progression import progress
    from planner.plan import ActionNode
    from planner.validation.belief_check import BeliefChecker

    checker = BeliefChecker(corridor)
    start = initial_belief(corridor)
    inner = ActionNode("move c2 c3", ActionNode("pickup c3", None))  # ball may be elsewhere
    plan = ActionNode("move c1 c2", inner)
    first = checker.check(plan, start)
    assert first is not None and first.step == 2 and first.action == "pickup c3"
    assert checker.check(plan, start) == first  # remembered, same answer
    moved = progress(corridor.actions[corridor.by_label["move c1 c2"]], start)
    again = checker.check(inner, moved)  # an ancestor's failure, counted from here
    assert again is not None and again.step == 1 and again.reason == first.reason
    fresh = BeliefChecker(corridor).check(inner, moved)
    assert fresh == again


def test_a_failed_search_runs_again_with_the_other_tie_break_then_the_engine(
    monkeypatch,
    corridor,  # noqa: F811
) -> None:
    import importlib
    import time

    from planner.belief.factored import initial_belief
    from planner.search.conditional import ConditionalSearch, SearchFailed, SearchLimits

    solve_module = importlib.import_module("planner.solve")
    attempts = []

    def run(self, worlds):  # type: ignore[no-untyped-def]
        attempts.append(getattr(self.guides.classical, "later_first", "engine"))
        if len(attempts) < 3:
            raise SearchFailed("scripted failure")
        return "the plan"

    monkeypatch.setattr(ConditionalSearch, "run", run)
    engine = never()
    limits = SearchLimits(deadline=time.monotonic() + 10)
    first = FirstSearch(corridor, engine)
    found = solve_module._search(
        corridor, initial_belief(corridor), first, engine, limits
    )
    assert found == "the plan" and attempts == [True, False, "engine"]


def test_over_the_breadth_first_budget_the_greedy_search_settles_a_query(
    corridor,  # noqa: F811
) -> None:
    engine = never()
    first = FirstSearch(corridor, engine, Budget(tests=1))
    worlds = [w for w in initial_worlds(corridor) if not corridor.goal_test(w)]
    results = first.solve([Query(w) for w in worlds], timeout=10.0)
    for world, result in zip(worlds, results, strict=True):
        assert result.status is CallStatus.SOLVED
        assert_reaches_goal(corridor, world, result.plan)
    assert engine.calls == 0 and first.searched == len(worlds)


def test_among_shortest_plans_the_one_avoiding_unknown_atoms_is_taken(tmp_path) -> None:
    from planner.grounding.ground import ground

    # Two ways of two steps from a to d, through b or c (whose `open` is unknown).
    (tmp_path / "d.pddl").write_text(
        """(define (domain two) (:requirements :strips :typing) (:types cell)
      (:predicates (at ?c - cell) (adj ?a ?b - cell) (open ?c - cell))
      (:action move :parameters (?a ?b - cell)
        :precondition (and (adj ?a ?b) (at ?a) (open ?b))
        :effect (and (not (at ?a)) (at ?b)))
      (:action look :parameters (?c - cell) :precondition (at ?c) :observe (open ?c)))"""
    )
    (tmp_path / "p.pddl").write_text(
        """(define (problem p) (:domain two) (:objects a b c d - cell)
      (:init (at a) (adj a b) (adj b d) (adj a c) (adj c d) (open b) (open d)
        (unknown (open c)))
      (:goal (at d)))"""
    )
    task = ground(read_problem(tmp_path / "d.pddl", tmp_path / "p.pddl"))
    open_c = 1 << task.atoms.index(("open", ("c",)))
    world = task.init | open_c  # the world where c is open
    first = FirstSearch(task, never())
    via = {}
    for avoid in (0, open_c):
        [result] = first.solve([Query(world, None, avoid)], timeout=10.0)
        via[avoid] = [task.actions[i].label for i in result.plan]
    assert via[0] == ["move a c", "move c d"]  # the tie-break alone: the later action
    assert via[open_c] == ["move a b", "move b d"]
