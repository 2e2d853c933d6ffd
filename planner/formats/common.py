"""What the plan formats share: the error, the numbering of shared nodes, branch keys.

Shared sub-plans (a DAG) are written once: in JSON the first occurrence carries ``"id"`` and
later ones are ``{"ref": id}``; the text and Lisp forms label a shared node ``@id`` where it first
appears and write ``goto @id`` / ``(:goto id)`` where it recurs, so no format grows
exponentially when the plan does not. :func:`shared_nodes` gives those labels.
"""

from __future__ import annotations

from collections import Counter

from planner.plan import ActionNode, Outcome, Plan, iter_nodes

FORMATS = ("tree", "lisp", "json", "dot")


class PlanFormatError(ValueError):
    """A plan document that does not describe a plan."""


def shown(value: object, limit: int = 60) -> str:
    """Return a short text of a JSON value or an s-expression, for a message.

    Walks with a stack (a value nested thousands deep is shown without recursing)
    and stops at ``limit`` characters.

    >>> shown({"action": ["a", 1, None]})
    "{'action': ['a', 1, None]}"
    >>> shown([[[[[["x"]]]]]], limit=6)
    '[[[[[[...'
    """
    out: list[str] = []
    size = 0
    stack: list[object] = [value]
    while stack and size <= limit:
        item = stack.pop()
        if isinstance(item, _Raw):
            text = str(item)
        elif isinstance(item, dict):
            text = "{"
            parts: list[object] = []
            for i, (key, val) in enumerate(item.items()):
                parts += [_Raw(", ")] if i else []
                parts += [_Raw(f"{key!r}: "), val]
            stack += [_Raw("}"), *reversed(parts)]
        elif isinstance(item, (list, tuple)):
            text = "["
            parts = []
            for i, val in enumerate(item):
                parts += [_Raw(", ")] if i else []
                parts.append(val)
            stack += [_Raw("]"), *reversed(parts)]
        else:
            text = repr(item)[:limit]
        out.append(text)
        size += len(text)
    whole = "".join(out)
    return whole if size <= limit and not stack else whole[:limit] + "..."


class _Raw(str):
    """Punctuation on :func:`shown`'s stack (as opposed to a value to show)."""


def shared_nodes(plan: Plan) -> dict[int, int]:
    """Number the nodes with more than one parent: ``id(node) -> label``."""
    parents: Counter[int] = Counter()
    for node in iter_nodes(plan):
        kids = (
            [node.next]
            if isinstance(node, ActionNode)
            else [c for _, c in node.branches]
        )
        for kid in kids:
            if kid is not None:
                parents[id(kid)] += 1
    shared = [n for n in iter_nodes(plan) if parents[id(n)] > 1]
    return {id(n): i for i, n in enumerate(shared, start=1)}


def outcome_key(outcome: Outcome) -> str:
    """Return the JSON branch key of ``outcome``: ``"true"``, ``"false"``, ``"true,false"``."""
    return ",".join("true" if v else "false" for v in outcome)


def parse_outcome_key(key: str) -> Outcome:
    """Invert :func:`outcome_key`."""
    values = []
    for part in key.split(","):
        if part not in ("true", "false"):
            raise PlanFormatError(f"bad branch label {key!r}")
        values.append(part == "true")
    return tuple(values)
