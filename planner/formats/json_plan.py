"""Write a conditional plan, or a whole result, as JSON; read a plan back from it.

A node is ``{"action": ..., "next": ...}`` or ``{"action": ..., "observes": ...,
"branches": {"true": ..., "false": ...}}``; the goal is ``null``, a fail leaf
``{"fail": true}``; a shared node carries ``"id"`` where it is first written and is
``{"ref": id}`` elsewhere. Written and read iteratively, so a plan of any depth fits.
"""

from __future__ import annotations

from typing import Any

from planner.formats import json_deep
from planner.formats.common import (
    PlanFormatError,
    outcome_key,
    parse_outcome_key,
    shared_nodes,
    shown,
)
from planner.plan import FAIL, ActionNode, FailNode, Node, Plan, SenseNode


def node_to_json(plan: Plan) -> Any:
    """Return the JSON value (dicts and lists) of ``plan``; see the module docstring.

    Iterative, so a plan of any depth can be written (with :func:`json_text`). The goal is
    ``null``, a fail leaf ``{"fail": true}``.

    >>> node_to_json(ActionNode("open c", None))
    {'action': 'open c', 'next': None}
    """
    labels = shared_nodes(plan)
    seen: set[int] = set()
    root: dict[str, Any] = {"plan": None}
    # Depth first, children pushed last-first: the order (and so which occurrence of a
    # shared node is written whole) is that of a recursive walk.
    stack: list[tuple[Plan, dict[str, Any], str]] = [(plan, root, "plan")]
    while stack:
        node, parent, key = stack.pop()
        if node is None:
            parent[key] = None
            continue
        if isinstance(node, FailNode):
            parent[key] = {"fail": True}
            continue
        tag = labels.get(id(node))
        if tag is not None and id(node) in seen:
            parent[key] = {"ref": tag}
            continue
        out: dict[str, Any] = {}
        if tag is not None:
            seen.add(id(node))
            out["id"] = tag
        out["action"] = node.action
        parent[key] = out
        if isinstance(node, ActionNode):
            out["next"] = None
            stack.append((node.next, out, "next"))
            continue
        out["observes"] = (
            node.observes[0] if len(node.observes) == 1 else list(node.observes)
        )
        branches: dict[str, Any] = {outcome_key(o): None for o, _ in node.branches}
        out["branches"] = branches
        stack.extend((c, branches, outcome_key(o)) for o, c in reversed(node.branches))
    return root["plan"]


def node_from_json(value: Any) -> Plan:
    """Rebuild a plan from :func:`node_to_json` output (iteratively: any depth).

    Raises:
        PlanFormatError: for anything that is not a plan, or a ``ref`` to an unknown id.
    """
    by_id: dict[Any, Node] = {}
    root: list[Plan] = [None]
    # ("enter", value, slots, index) decodes value into slots[index]; ("exit", ...) builds
    # a node once its children are decoded.
    stack: list[tuple[Any, ...]] = [("enter", value, root, 0)]
    while stack:
        frame = stack.pop()
        if frame[0] == "exit":
            _, v, slots, index, action, observes, outcomes, built = frame
            node: Node
            if outcomes is None:
                node = ActionNode(action, built[0])
            else:
                try:
                    node = SenseNode(
                        action, observes, tuple(zip(outcomes, built, strict=True))
                    )
                except ValueError as error:
                    raise PlanFormatError(str(error)) from None
            if "id" in v:
                by_id[v["id"]] = node
            slots[index] = node
            continue
        _, v, slots, index = frame
        if v is None:
            continue
        if not isinstance(v, dict):
            raise PlanFormatError(
                f"a plan node must be an object or null, not {shown(v)}"
            )
        if v.get("fail") is True and len(v) == 1:
            slots[index] = FAIL
            continue
        if "ref" in v:
            ref = v["ref"]
            if ref not in by_id:
                raise PlanFormatError(f"ref {ref!r} points to no earlier node")
            slots[index] = by_id[ref]
            continue
        action = v.get("action")
        if not isinstance(action, str) or not action.strip():
            raise PlanFormatError(f"a plan node needs an action, got {shown(v)}")
        action = " ".join(action.lower().split())
        if "branches" not in v:
            after: list[Plan] = [None]
            stack.append(("exit", v, slots, index, action, (), None, after))
            stack.append(("enter", v.get("next"), after, 0))
            continue
        raw = v.get("observes")
        obs = (raw,) if isinstance(raw, str) else tuple(raw or ())
        branches = v["branches"]
        if not isinstance(branches, dict):
            raise PlanFormatError(f"branches of {action!r} must be an object")
        observes = tuple(" ".join(o.lower().split()) for o in obs)
        outcomes = [parse_outcome_key(k) for k in branches]
        kids: list[Plan] = [None] * len(outcomes)
        stack.append(("exit", v, slots, index, action, observes, outcomes, kids))
        children = list(branches.values())
        stack.extend(
            ("enter", children[i], kids, i) for i in reversed(range(len(kids)))
        )
    return root[0]


#: The deepest level :func:`json_text` indents; deeper, a plan goes on in one line (a
#: plan node nests its successor, so indenting every level grows as depth times size).
INDENTED_LEVELS = 64


def json_text(value: Any, indent: int | None = 2) -> str:
    """Return JSON text of ``value`` for plans of any depth.

    As ``json.dumps`` writes it, down to :data:`INDENTED_LEVELS` levels; deeper, on one line.
    """
    return json_deep.dumps(value, indent=indent, max_levels=INDENTED_LEVELS)


def result_to_json(result: Any) -> dict[str, Any]:
    """Return the JSON document of a :class:`planner.solve.PlanResult`."""
    return {
        "status": result.status.value,
        "engine": result.engine,
        "time_s": round(result.time_s, 4),
        "plan": node_to_json(result.plan) if result.status.value == "solved" else None,
        "stats": {
            "nodes": result.nodes,
            "sensing": result.sensing,
            "depth": result.depth,
            "classical_calls": result.classical_calls,
            **(
                {"failed_worlds": result.failed_worlds}
                if getattr(result, "failed_worlds", 0)
                else {}
            ),
        },
        **({"message": result.message} if result.message else {}),
        **(
            {
                "proof": {
                    "world": list(proof.world),
                    "relaxation": proof.relaxation,
                    "by": proof.by,
                }
            }
            if (proof := getattr(result, "proof", None)) is not None
            else {}
        ),
    }
