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

