"""Write conditional plans as text trees, seed-paper Lisp, Graphviz DOT and JSON; read JSON back.

Shared sub-plans (a DAG) are written once: in JSON the first occurrence carries ``"id"`` and
later ones are ``{"ref": id}``; the text and Lisp forms label a shared node ``@id`` where it first
appears and write ``goto @id`` / ``(:goto id)`` where it recurs, so no format grows
exponentially when the plan does not.
"""

from __future__ import annotations

import json
from collections import Counter
from typing import Any

from planner import json_deep
from planner.plan import (
    FAIL,
    ActionNode,
    FailNode,
    Node,
    Outcome,
    Plan,
    SenseNode,
    iter_nodes,
)

FORMATS = ("tree", "lisp", "json", "dot")


class PlanFormatError(ValueError):
    """A plan document that does not describe a plan."""


def _shared(plan: Plan) -> dict[int, int]:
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


def to_tree(plan: Plan) -> str:
    """Return a readable indented tree of ``plan``.

    A branch that ends reads ``(goal)``, a fail leaf ``(fail)``; the empty plan (``None``)
    reads ``(empty plan)``, which claims nothing: it is also what an unsolved result holds.

    >>> print(to_tree(ActionNode("open c", None)))
    open c
    (goal)
    >>> to_tree(None)
    '(empty plan)'
    """
    if plan is None:
        return "(empty plan)"
    labels = _shared(plan)
    seen: set[int] = set()
    lines: list[str] = []

    def walk(node: Plan, indent: str) -> None:
        while True:
            if node is None:
                lines.append(f"{indent}(goal)")
                return
            if isinstance(node, FailNode):
                lines.append(f"{indent}(fail)")
                return
            tag = labels.get(id(node))
            if tag is not None and id(node) in seen:
                lines.append(f"{indent}goto @{tag}")
                return
            seen.add(id(node))
            prefix = f"@{tag}: " if tag is not None else ""
            if isinstance(node, ActionNode):
                lines.append(f"{indent}{prefix}{node.action}")
                node = node.next
                continue
            lines.append(f"{indent}{prefix}{node.action}  ? {', '.join(node.observes)}")
            for outcome, child in node.branches:
                lines.append(f"{indent}  if {outcome_key(outcome)}:")
                walk(child, indent + "    ")
            return

    walk(plan, "")
    return "\n".join(lines)


def to_lisp(plan: Plan) -> str:
    """Return ``plan`` in the Lisp-like form of the seed paper (Section 4.1).

    >>> from planner.plan import SenseNode
    >>> to_lisp(SenseNode("observe c", ("white-label c",), (((True,), None),)))
    '((observe c) (if ((white-label c . true)) (:success)))'
    """
    labels = _shared(plan)
    seen: set[int] = set()

    def seq(node: Plan) -> str:
        if node is None:
            return "(:success)"
        if isinstance(node, FailNode):
            return "(:fail)"
        items: list[str] = []
        while node is not None:
            if isinstance(node, FailNode):
                items.append("(:fail)")
                break
            tag = labels.get(id(node))
            if tag is not None:
                if id(node) in seen:
                    items.append(f"(:goto {tag})")
                    break
                seen.add(id(node))
                items.append(f"(:label {tag})")
            items.append(f"({node.action})")
            if isinstance(node, ActionNode):
                node = node.next
                if node is None:
                    items.append("(:success)")
                continue
            for outcome, child in node.branches:
                facts = " ".join(
                    f"({atom} . {'true' if v else 'false'})"
                    for atom, v in zip(node.observes, outcome, strict=True)
                )
                items.append(f"(if ({facts}) {seq(child)})")
            break
        return "(" + " ".join(items) + ")"

    return seq(plan)


def to_dot(plan: Plan, name: str = "plan") -> str:
    """Return ``plan`` as a Graphviz digraph (one node per distinct plan node)."""
    index = {id(n): i for i, n in enumerate(iter_nodes(plan))}
    lines = [f'digraph "{name}" {{', "  node [shape=box, fontname=Helvetica];"]
    lines.append('  goal [label="goal", shape=doublecircle];')
    lines.append('  fail [label="fail", shape=octagon];')
    for node in iter_nodes(plan):
        i = index[id(node)]
        shape = "box" if isinstance(node, ActionNode) else "diamond"
        label = node.action.replace('"', r"\"")
        lines.append(f'  n{i} [label="{label}", shape={shape}];')
        if isinstance(node, ActionNode):
            target = _dot_target(node.next, index)
            lines.append(f"  n{i} -> {target};")
        else:
            for outcome, child in node.branches:
                target = _dot_target(child, index)
                lines.append(f'  n{i} -> {target} [label="{outcome_key(outcome)}"];')
    if plan is not None:
        lines.append(f"  start [shape=point]; start -> {_dot_target(plan, index)};")
    lines.append("}")
    return "\n".join(lines)


def _dot_target(plan: Plan, index: dict[int, int]) -> str:
    if plan is None:
        return "goal"
    if isinstance(plan, FailNode):
        return "fail"
    return f"n{index[id(plan)]}"


def node_to_json(plan: Plan) -> Any:
    """Return the JSON value (dicts and lists) of ``plan``; see the module docstring.

    Iterative, so a plan of any depth can be written (with :func:`json_text`). The goal is
    ``null``, a fail leaf ``{"fail": true}``.

    >>> node_to_json(ActionNode("open c", None))
    {'action': 'open c', 'next': None}
    """
    labels = _shared(plan)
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
            raise PlanFormatError(f"a plan node must be an object or null, not {v!r}")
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
            raise PlanFormatError(f"a plan node needs an action, got {v!r}")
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


def json_text(value: Any, indent: int | None = 2) -> str:
    """Return JSON text of ``value`` (as ``json.dumps`` writes it) for plans of any depth."""
    return json_deep.dumps(value, indent=indent)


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
    }


def plan_from_document(text: str) -> Plan:
    """Read a plan from JSON text (a result document with ``"plan"``, or a bare node).

    Text that starts with ``(`` is read as the seed paper's Lisp form
    (:func:`planner.lisp_plan.from_lisp`).

    Raises:
        PlanFormatError: if the text is not JSON or not a plan.
    """
    if text.lstrip().startswith("("):
        from planner.lisp_plan import from_lisp  # it builds on this module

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
