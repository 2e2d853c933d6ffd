"""Read a plan document: JSON (a result or a bare node) or the seed paper's Lisp form."""

from __future__ import annotations

import json

from planner.formats import json_deep
from planner.formats.common import PlanFormatError
from planner.formats.json_plan import node_from_json
from planner.formats.lisp import from_lisp
from planner.plan import Plan


def plan_from_document(text: str) -> Plan:
    """Read a plan from JSON text (a result document with ``"plan"``, or a bare node).

    Text that starts with ``(`` is read as the seed paper's Lisp form
    (:func:`planner.formats.lisp.from_lisp`).

    Raises:
        PlanFormatError: if the text is not JSON or not a plan.
    """
    if text.lstrip().startswith("("):
        return from_lisp(text)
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
