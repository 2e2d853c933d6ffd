"""Hard edges met as a new user: each defect blamed on its own file and line, in one line."""

from __future__ import annotations

import json
import warnings

import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner import (
    json_text,
    node_from_json,
    node_to_json,
    plan_from_document,
    to_tree,
)
from planner.classical.engines import EngineLimitation
from planner.formats import json_deep
from planner.plan import ActionNode, SenseNode, plan_stats
from planner.reading.pddl import PddlError, PddlWarning, read_problem_text
from planner.solve import solve

DOMAIN = """(define (domain lamp)
  (:requirements :strips :typing)
  (:types room)
  (:predicates (in ?r - room) (lit ?r - room))
  (:action switch
    :parameters (?r - room)
    :precondition (in ?r)
    :effect (lit ?r)))
"""

PROBLEM = """(define (problem lamp-1)
  (:domain lamp)
  (:objects kitchen - room)
  (:init (in kitchen))
  (:goal (lit kitchen)))
"""


def _read(domain=DOMAIN, problem=PROBLEM):
    return read_problem_text(domain, problem, "d.pddl", "p.pddl")


def _error(domain=DOMAIN, problem=PROBLEM) -> PddlError:
    with pytest.raises(PddlError) as caught:
        _read(domain, problem)
    message = str(caught.value)
    assert "\n" not in message  # one line
    return caught.value


@pytest.mark.parametrize(
    "problem, words",
    [
        ("", "the problem file is empty"),
        ("; only a comment\n", "the problem file is empty"),
        (PROBLEM.replace("(lit kitchen)))", "(lit chamber)))"), "chamber"),
        (PROBLEM.replace("(in kitchen))", "(in kitchen) (dark kitchen))"), "dark"),
        (
            PROBLEM.replace("kitchen - room", "kitchen - place"),
            "line 3: undefined name 'place'",
        ),
        (
            PROBLEM.replace(
                "(:goal (lit kitchen)))", "(:goal (lit kitchen)) (:goal (in kitchen)))"
            ),
            "line 5: a second :goal section",
        ),
    ],
)
def test_a_defect_of_the_problem_is_blamed_on_the_problem(problem, words):
    error = _error(problem=problem)
    assert error.path == "p.pddl"
    assert words in error.message


def test_the_readers_message_is_kept_whole():
    error = _error(problem=PROBLEM.replace("(lit kitchen)))", "(lit chamber)))"))
    assert "line: 5" in error.message  # the position the reader gave, not cut off


def test_a_duplicate_action_is_blamed_on_the_domain():
    action = DOMAIN[DOMAIN.index("  (:action") : -2]
    twice = DOMAIN[:-2] + "\n" + action + ")\n"
    error = _error(domain=twice)
    assert error.path == "d.pddl"
    assert error.message == "line 9: action 'switch' is defined twice"


def test_an_unknown_requirement_is_named():
    error = _error(domain=DOMAIN.replace(":typing)", ":typing :teleportation)"))
    assert error.path == "d.pddl"
    assert error.message == "line 2: unknown :requirements keyword ':teleportation'"


def test_an_empty_domain_is_blamed_on_the_domain():
    error = _error(domain="")
    assert (error.path, error.message) == ("d.pddl", "the domain file is empty")


def test_another_domain_name_warns_and_reads_on():
    with pytest.warns(PddlWarning, match="p.pddl: the problem is for domain 'lamps'"):
        problem = _read(problem=PROBLEM.replace("(:domain lamp)", "(:domain lamps)"))
    assert problem.name == "lamp-1"


def test_a_problem_of_another_domain_that_cannot_be_read_is_one_error_saying_so():
    problem = PROBLEM.replace("(:domain lamp)", "(:domain lamps)")
    with warnings.catch_warnings():
        warnings.simplefilter("error", PddlWarning)  # no warning beside the error
        error = _error(problem=problem.replace("(lit kitchen)))", "(lit chamber)))"))
    assert error.path == "p.pddl" and "chamber" in error.message
    assert error.message.endswith(
        "(the problem is for domain 'lamps', the domain file defines 'lamp')"
    )


def test_the_same_domain_name_in_other_case_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", PddlWarning)
        _read(problem=PROBLEM.replace("(:domain lamp)", "(:domain LAMP)"))


def test_pyperplan_names_the_feature_it_lacks_and_suggests_fast_downward():
    domain = DOMAIN.replace(":typing)", ":typing :negative-preconditions)").replace(
        ":precondition (in ?r)", ":precondition (and (in ?r) (not (lit ?r)))"
    )
    problem = _read(domain=domain)
    with pytest.raises(EngineLimitation) as caught:
        solve(problem, engine="pyperplan", timeout=30)
    assert str(caught.value) == (
        "pyperplan does not support negative preconditions (action switch kitchen): "
        "use --engine fast-downward"
    )


def test_negations_folded_away_with_static_atoms_are_no_limitation():
    domain = DOMAIN.replace(
        "(:predicates (in ?r - room) (lit ?r - room))",
        "(:predicates (in ?r - room) (lit ?r - room) (broken ?r - room))",
    ).replace(":precondition (in ?r)", ":precondition (and (in ?r) (not (broken ?r)))")
    result = solve(_read(domain=domain), engine="pyperplan", timeout=30)
    assert result.status.value == "solved"


def test_the_empty_plan_claims_nothing():
    assert to_tree(None) == "(empty plan)"
    assert to_tree(ActionNode("switch kitchen", None)).endswith("(goal)")


def _corridor(rooms: int):
    node = None
    for i in range(rooms - 1, 0, -1):
        node = ActionNode(f"move r{i} r{i + 1}", node)
    return node


def test_a_1100_room_corridor_round_trips_through_json_text():
    plan = _corridor(1100)
    text = json_text({"status": "solved", "plan": node_to_json(plan)})
    back = plan_from_document(text)
    assert plan_stats(back).depth == 1099
    assert json_text(node_to_json(back)) == json_text(node_to_json(plan))


def test_a_deep_chain_of_sensing_round_trips():
    node = None
    for i in range(1500):
        node = SenseNode(
            f"look c{i}", (f"ball-at c{i}",), (((True,), None), ((False,), node))
        )
    back = node_from_json(json_deep.loads(json_text(node_to_json(node))))
    assert plan_stats(back).sensing == 1500


def test_shared_nodes_are_written_once_and_read_back_shared():
    tail = ActionNode("pickup c2", None)
    plan = SenseNode(
        "look c1",
        ("ball-at c1",),
        (((True,), ActionNode("move c1 c2", tail)), ((False,), tail)),
    )
    value = node_to_json(plan)
    assert value["branches"]["false"] == {"ref": 1}
    back = node_from_json(value)
    assert back.branches[0][1].next is back.branches[1][1]


_json = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(max_size=5),
    lambda kids: (
        st.lists(kids, max_size=3)
        | st.dictionaries(st.text(max_size=3), kids, max_size=3)
    ),
    max_leaves=12,
)


@given(_json, st.sampled_from([None, 2]))
def test_json_text_is_what_json_writes_and_reads(value, indent):
    text = json_deep.dumps(value, indent=indent)
    assert text == json.dumps(value, indent=indent)
    assert json_deep.loads(text) == value


@pytest.mark.parametrize(
    "text", ["", "{", '{"a" 1}', "[1,]", "[1] 2", "nul", '{"a": [}']
)
def test_bad_json_is_a_decode_error_with_a_position(text):
    with pytest.raises(json.JSONDecodeError):
        json_deep.loads(text)


@pytest.mark.parametrize("where", ["goal", "precondition"])
def test_a_formula_built_in_python_nested_thousands_deep_is_refused_by_name(where):
    from unified_planning.shortcuts import (
        And,
        BoolType,
        Fluent,
        InstantaneousAction,
        Or,
    )
    from unified_planning.shortcuts import Problem as UPProblem

    from planner import GroundingError

    x = Fluent("x", BoolType())
    deep = x()
    for i in range(5000):
        deep = And(deep, x) if i % 2 else Or(deep, x)
    problem = UPProblem("deep")
    problem.add_fluent(x, default_initial_value=False)
    act = InstantaneousAction("act")
    act.add_effect(x, True)
    if where == "precondition":
        act.add_precondition(deep)
        problem.add_goal(x)
    else:
        problem.add_goal(deep)
    problem.add_action(act)
    with pytest.raises(GroundingError, match=f"the {where}.* deeper than 48 levels"):
        solve(problem, timeout=30)
