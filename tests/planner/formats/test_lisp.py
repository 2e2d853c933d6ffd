"""The seed paper's Lisp form read back: round trips, sharing, (:fail), and bad text."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import PlanFormatError, node_to_json, plan_from_document, to_lisp
from planner.formats.lisp import from_lisp
from planner.plan import FAIL, ActionNode, SenseNode

from ..test_allow_fail import SEED_PLAN
from .test_formats import shared_plan

labels = st.sampled_from(["a x", "b y", "c x y"])


@st.composite
def plans(draw, depth=0):
    """Plans with goal and fail leaves, and a sub-plan shared by two branches."""
    if depth > 3 or draw(st.booleans()):
        leaf = draw(st.sampled_from([None, FAIL]))
        return leaf if draw(st.booleans()) else ActionNode(draw(labels), leaf)
    if draw(st.booleans()):
        return ActionNode(draw(labels), draw(plans(depth + 1)))
    first = draw(plans(depth + 1))
    second = first if draw(st.booleans()) else draw(plans(depth + 1))
    return SenseNode(draw(labels), ("p x",), (((True,), first), ((False,), second)))


@settings(max_examples=80, deadline=None)
@given(plans())
def test_lisp_round_trip_keeps_the_plan_and_its_sharing(plan):
    text = to_lisp(plan)
    back = from_lisp(text)
    assert to_lisp(back) == text
    assert node_to_json(back) == node_to_json(plan)


def test_the_seed_plan_reads_back_and_documents_take_lisp():
    assert to_lisp(from_lisp(SEED_PLAN)) == SEED_PLAN
    assert to_lisp(plan_from_document("\n" + SEED_PLAN)) == SEED_PLAN
    text = to_lisp(shared_plan())
    assert "(:goto 1)" in text and to_lisp(from_lisp(text)) == text


@pytest.mark.parametrize(
    "text, says",
    [
        ("((gonear c)", "never closed"),
        ("((gonear c) (:goto 7))", "no earlier label"),
        ("((gonear c))", "ends without"),
        ("((observe c) (if ((white-label c)) (:success)))", "atom . true|false"),
        ("((gonear c) (:success) (gonear b))", "after the end"),
        ("(a) (b)", "one parenthesised list"),
    ],
)
def test_bad_lisp_is_one_format_error(text, says):
    with pytest.raises(PlanFormatError, match=says):
        from_lisp(text)
