"""The tree and the digraph read back: round trips, sharing, fail leaves, and bad text."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from planner import PlanFormatError, node_to_json, plan_from_document, to_dot, to_tree
from planner.formats.dot import from_dot
from planner.formats.tree import from_tree
from planner.plan import FAIL

from .test_lisp import plans


@settings(max_examples=80, deadline=None)
@given(plans())
def test_the_tree_round_trips_with_its_sharing(plan):
    text = to_tree(plan)
    back = plan_from_document(text)
    assert to_tree(back) == text
    assert node_to_json(back) == node_to_json(plan)


@settings(max_examples=80, deadline=None)
@given(plans())
def test_the_digraph_round_trips_with_its_sharing(plan):
    text = to_dot(plan)
    back = from_dot(text)
    assert to_dot(back) == text
    assert node_to_json(back) == node_to_json(plan)


def test_the_empty_plan_and_a_failure_at_once_read_back():
    for plan in (None, FAIL):
        assert plan_from_document(to_tree(plan)) is plan
        assert plan_from_document(to_dot(plan)) is plan


@pytest.mark.parametrize(
    "text, says",
    [
        ("look c  ? ball c\n(goal)", "line 2: a sensing step without an 'if' branch"),
        ("move a\n  (goal)", "line 2: indented 2 spaces where 0 are due"),
        ("move a\ngoto @3", "goto @3 names no label"),
        ("move a", "ends without (goal)"),
        ("@1: move a\ngoto @1", "loops back to 'move a'"),
        ("move a\n(goal)\n\nmove b\n(goal)", "line 4: a section after the tree"),
        ("move a\n(goal)\n\n@4: move b\n(goal)", "line 4: nothing goes to section @4"),
        ("look c  ? ball c\n  if maybe:\n    (goal)", "bad branch label 'maybe'"),
    ],
)
def test_bad_tree_is_one_format_error(text, says):
    with pytest.raises(
        PlanFormatError, match=says.replace("(", r"\(").replace(")", r"\)")
    ):
        from_tree(text)


@pytest.mark.parametrize(
    "text, says",
    [
        ("graph x {\n}", "starts with"),
        ('digraph "p" {\n  n0 -> goal;\n}', "an edge from n0 before it"),
        (
            'digraph "p" {\n  n0 [label="a", shape=box];\n  start [shape=point]; start -> n0;\n}',
            "has 0 edges, not one",
        ),
        (
            'digraph "p" {\n  start [shape=point]; start -> n4;\n}',
            "node 4, which is not written",
        ),
        (
            'digraph "p" {\n  n0 [label="look c", shape=diamond];\n}',
            "labelled as an action",
        ),
        ('digraph "p" {\n  rankdir=LR;\n}', "line 2: not a line of a plan digraph"),
    ],
)
def test_bad_digraph_is_one_format_error(text, says):
    with pytest.raises(PlanFormatError, match=says):
        from_dot(text)
