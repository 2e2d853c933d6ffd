"""Read a plan document in any of the four forms the planner writes.

JSON (a result document with ``"plan"``, or a bare node), the seed paper's Lisp form, the
indented tree and the Graphviz digraph, told apart by how the text starts.
"""

from __future__ import annotations

import json

from planner.formats import json_deep
from planner.formats.common import PlanFormatError
from planner.formats.dot import from_dot
from planner.formats.json_plan import node_from_json
from planner.formats.lisp import from_lisp
from planner.formats.tree import EMPTY, from_tree
from planner.plan import Plan

#: The trees that start with a parenthesis: the empty plan and a plan that fails at once.
_TREE_LEAVES = (EMPTY, "(fail)")


def plan_from_document(text: str) -> Plan:
    """Read a plan from the text of a plan document.

    Text that starts with ``{``, ``[`` or ``null`` is JSON (a result document with
    ``"plan"``, or a bare node); with ``(``, the seed paper's Lisp form
    (:func:`planner.formats.lisp.from_lisp`); with ``digraph``, the Graphviz form
    (:func:`planner.formats.dot.from_dot`); anything else, the indented tree
    (:func:`planner.formats.tree.from_tree`).

    Raises:
        PlanFormatError: if the text is not a plan in the form it starts as.
    """
    start = text.lstrip()
    if start.rstrip() in _TREE_LEAVES:
        return from_tree(text)
    if start.startswith("("):
        return from_lisp(text)
    if start.startswith("digraph"):
        return from_dot(text)
    if start and start[0] not in "{[" and not start.startswith("null"):
        return from_tree(text)
    try:
        value = json_deep.loads(text)
    except json.JSONDecodeError as error:
        raise PlanFormatError(f"not JSON: {error.msg} at line {error.lineno}") from None
    if isinstance(value, dict) and "status" in value and "plan" in value:
        if value["status"] != "solved":
            raise PlanFormatError(
                f"the document holds no plan (status {value['status']!r})"
            )
        value = value["plan"]
    return node_from_json(value)
