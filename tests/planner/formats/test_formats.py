import json

from hypothesis import given, settings
from hypothesis import strategies as st

from planner import (
    json_text,
    node_from_json,
    node_to_json,
    plan_from_document,
    result_to_json,
    to_dot,
    to_lisp,
    to_tree,
)
from planner.plan import ActionNode, SenseNode, plan_stats
from planner.up.plans import to_contingent_plan

from ..cases import BENCH, WORLDS


def shared_plan():
    tail = ActionNode("move v1 v2 e2", None)
    return SenseNode(
        "edge-obs v0 e0",
        ("traversable e0",),
        (
            ((True,), ActionNode("move v0 v1 e0", tail)),
            ((False,), ActionNode("move v0 v1 e1", tail)),
        ),
    )


def test_json_round_trip_keeps_sharing():
    plan = shared_plan()
    doc = node_to_json(plan)
    text = json.dumps(doc)
    assert '"ref"' in text
    back = node_from_json(json.loads(text))
    assert node_to_json(back) == doc
    assert plan_stats(back) == plan_stats(plan)
    assert plan_stats(back).nodes == 4


def test_json_node_shape_matches_the_contract():
    doc = node_to_json(shared_plan())
    assert doc["action"] == "edge-obs v0 e0"
    assert doc["observes"] == "traversable e0"
    assert set(doc["branches"]) == {"true", "false"}
    assert doc["branches"]["true"]["next"]["next"] is None


def test_solved_result_round_trips(solve_cached):
    _, result = solve_cached(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl"
    )
    doc = result_to_json(result)
    assert doc["status"] == "solved" and doc["engine"] == "pyperplan"
    assert set(doc["stats"]) == {"nodes", "sensing", "depth", "classical_calls"}
    back = plan_from_document(json.dumps(doc))
    assert node_to_json(back) == doc["plan"]


def test_text_forms_write_shared_nodes_once():
    plan = shared_plan()
    tree = to_tree(plan)
    assert tree.count("move v1 v2 e2") == 1 and "goto @1" in tree
    lisp = to_lisp(plan)
    assert lisp.count("(move v1 v2 e2)") == 1 and "(:goto 1)" in lisp
    dot = to_dot(plan)
    assert dot.count('label="move v1 v2 e2"') == 1 and 'label="false"' in dot


def test_contingent_plan_conversion(solve_cached):
    problem, result = solve_cached(
        WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl"
    )
    plan = to_contingent_plan(result.plan, problem)
    root = plan.root_node
    assert root.action_instance.action.name == "gonear"
    sense = root.children[0][1]
    assert sense.action_instance.action.name == "observe"
    observations = [obs for obs, _ in sense.children]
    assert len(observations) == 1  # the other branch ends in the goal


labels = st.sampled_from(["a x", "b y", "c x y"])


@st.composite
def plans(draw, depth=0):
    if depth > 3 or draw(st.booleans()):
        return None if draw(st.booleans()) else ActionNode(draw(labels), None)
    if draw(st.booleans()):
        return ActionNode(draw(labels), draw(plans(depth + 1)))
    return SenseNode(
        draw(labels),
        ("p x",),
        (((True,), draw(plans(depth + 1))), ((False,), draw(plans(depth + 1)))),
    )


@settings(max_examples=60, deadline=None)
@given(plans())
def test_json_round_trip_property(plan):
    doc = node_to_json(plan)
    assert node_to_json(node_from_json(json.loads(json.dumps(doc)))) == doc


def test_bench_folder_is_there():
    assert (BENCH / "INDEX.md").is_file()


def test_a_plan_thousands_of_sensing_steps_deep_is_written_in_every_form():
    plan = None
    for i in range(2000):
        branches = (((True,), None), ((False,), plan))
        plan = SenseNode(f"observe b{i}", (f"tagged b{i}",), branches)
    lisp = to_lisp(plan)
    assert lisp.count("(if ") == 4000
    assert to_tree(plan).count("if false:") == 2000
    assert to_dot(plan).count("->") == 4001
    assert to_lisp(plan_from_document(json_text(node_to_json(plan)))) == lisp
