"""The conditional plans of a run as SVG trees, the branch taken highlighted.

The trace keeps each plan in the seed paper's Lisp form (``planner.to_lisp``);
:func:`parse_plan` reads it back into a display tree, :func:`mark_taken` walks
the run's step, skill and branch records through it, and :func:`plan_svg` lays
it out top-down (a sensing action's branches side by side).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from html import escape
from typing import Any

from planner.sexpr import SExpr, parse_all

ROW = 30
COLUMN = 240
BOX_H = 22


class PlanTextError(ValueError):
    """A plan text that is not the Lisp form ``planner.to_lisp`` writes."""


@dataclass(slots=True, eq=False)
class DisplayNode:
    """One node of a plan drawn as a tree (mutable: the walk marks it).

    Attributes:
        kind: ``action``, ``sense``, ``goal`` or ``goto``.
        text: The action, or the label a ``goto`` jumps to.
        children: ``(edge label, child)`` pairs.
        taken: The run passed through this node.
        outcome: ``ok``, ``failed`` or ``""`` (not run).
        message: The skill's message or the failure's reason.
    """

    kind: str
    text: str
    children: list[tuple[str, DisplayNode]] = field(default_factory=list)
    taken: bool = False
    outcome: str = ""
    message: str = ""


def parse_plan(text: str) -> DisplayNode:
    """Return the display tree of a plan written by ``planner.to_lisp``.

    Raises:
        PlanTextError: If the text is not such a plan.

    >>> root = parse_plan("((observe c) (if ((white-label c . true)) (:success)))")
    >>> root.kind, root.text, [(e, c.kind) for e, c in root.children]
    ('sense', 'observe c', [('white-label c = true', 'goal')])
    >>> root = parse_plan("((gonear c) (observe c) (if ((l c . false)) (:success)))")
    >>> root.kind, root.children[0][1].kind
    ('action', 'sense')
    """
    exprs = parse_all(text)
    if len(exprs) != 1 or not isinstance(exprs[0], list):
        raise PlanTextError(f"not a plan: {text[:60]!r}")
    if exprs[0] == []:
        return DisplayNode("goal", "(no plan)")
    return _sequence(exprs[0])


def _sequence(items: list[SExpr]) -> DisplayNode:
    items = [i for i in items if not (isinstance(i, list) and i[:1] == [":label"])]
    if not items:
        raise PlanTextError("an empty sequence")
    head = items[0]
    if not isinstance(head, list) or not head:
        raise PlanTextError(f"bad plan item {head!r}")
    if head[0] == ":success":
        return DisplayNode("goal", "goal")
    if head[0] == ":goto":
        return DisplayNode("goto", f"goto @{head[1]}")
    node = DisplayNode("action", " ".join(str(t) for t in head))
    rest = items[1:]
    branches = []
    for item in rest:  # a sensing action is followed directly by its branches
        if not (isinstance(item, list) and item[:1] == ["if"]):
            break
        branches.append(item)
    if branches:
        node.kind = "sense"
        for branch in branches:
            if len(branch) != 3 or not isinstance(branch[1], list):
                raise PlanTextError(f"bad branch {branch!r}")
            facts = ", ".join(
                " ".join(str(t) for t in fact[:-2]) + f" = {fact[-1]}"
                for fact in branch[1]
                if isinstance(fact, list)
            )
            body = branch[2]
            if not isinstance(body, list):
                raise PlanTextError(f"bad branch body {body!r}")
            child = (
                DisplayNode("goal", "goal") if body == [":success"] else _sequence(body)
            )
            node.children.append((facts, child))
    elif rest:
        node.children.append(("", _sequence(rest)))
    else:
        raise PlanTextError(f"{node.text} is followed by nothing")
    return node


def mark_taken(trees: list[DisplayNode], records: Iterable[Mapping[str, Any]]) -> None:
    """Mark the nodes the run went through, with each step's outcome.

    A step goes to the latest plan whose next node is that action (a sub-plan
    runs inside the plan that called it; a replan replaces the plan).

    Args:
        trees: The run's plans, in the order the trace gave them.
        records: The trace records.
    """
    cursors: list[DisplayNode | None] = list(trees)
    for tree in trees:
        tree.taken = True
    current: DisplayNode | None = None
    for record in records:
        kind = record.get("kind")
        if kind == "step":
            current = None
            for i in range(len(cursors) - 1, -1, -1):
                node = cursors[i]
                if node is not None and node.text == record["action"]:
                    current = node
                    node.taken = True
                    if node.kind == "action":
                        cursors[i] = node.children[0][1] if node.children else None
                    break
        elif kind == "skill" and current is not None:
            current.outcome = "ok" if record.get("success") else "failed"
            current.message = str(record.get("message", ""))
        elif kind == "branch" and current is not None and current.kind == "sense":
            observed = ", ".join(
                f"{a} = {str(v).lower()}" for a, v in record["observed"].items()
            )
            i = next(k for k, c in enumerate(cursors) if c is current)
            cursors[i] = None
            for label, child in current.children:
                if label == observed:
                    cursors[i] = child
        elif kind == "outcome":
            if record.get("success"):
                for i, node in enumerate(cursors):
                    if node is not None and node.kind == "goal":
                        node.taken = True
                        cursors[i] = None
            elif current is not None and not current.outcome:
                current.outcome = "failed"
                current.message = str(record.get("reason", ""))


def _width(node: DisplayNode) -> int:
    """Return the columns a subtree needs."""
    if node.kind == "sense":
        return max(1, sum(_width(c) for _, c in node.children))
    if node.children:
        return _width(node.children[0][1])
    return 1


def plan_svg(tree: DisplayNode, title: str = "plan") -> str:
    """Return the tree as an inline SVG (taken path bold blue, failures red).

    >>> svg = plan_svg(parse_plan("((gonear b) (:success))"))
    >>> svg.startswith('<svg class="plan"') and "gonear b" in svg
    True
    """
    boxes: list[str] = []
    lines: list[str] = []
    bottom = [0]

    def place(node: DisplayNode, column: int, row: int) -> tuple[float, float]:
        x = (column + _width(node) / 2.0) * COLUMN
        y = row * ROW + 10
        bottom[0] = max(bottom[0], row)
        colour = {"ok": "#2e7d32", "failed": "#c62828"}.get(node.outcome, "#1565c0")
        stroke = colour if node.taken else "#9e9e9e"
        fill = "#e3f2fd" if node.taken else "#fafafa"
        if node.outcome == "failed":
            fill = "#ffebee"
        mark = {"ok": " ✓", "failed": " ✗"}.get(node.outcome, "")
        text = node.text + ("  ?" if node.kind == "sense" else "") + mark
        tip = f"<title>{escape(node.message)}</title>" if node.message else ""
        width = COLUMN - 20
        boxes.append(
            f'<g class="node {node.kind}{" taken" if node.taken else ""}'
            f'{" " + node.outcome if node.outcome else ""}">{tip}'
            f'<rect x="{x - width / 2:.0f}" y="{y}" width="{width}" height="{BOX_H}" '
            f'rx="{11 if node.kind == "goal" else 3}" fill="{fill}" stroke="{stroke}" '
            f'stroke-width="{2.5 if node.taken else 1}"/>'
            f'<text x="{x:.0f}" y="{y + 15}" text-anchor="middle" font-size="11">'
            f"{escape(text[:38])}</text></g>"
        )
        offset = column
        for label, child in node.children:
            cx, cy = place(child, offset, row + 1 + (1 if label else 0))
            taken = node.taken and child.taken
            lines.append(
                f'<line x1="{x:.0f}" y1="{y + BOX_H}" x2="{cx:.0f}" y2="{cy}" '
                f'stroke="{"#1565c0" if taken else "#bdbdbd"}" '
                f'stroke-width="{2.5 if taken else 1}"/>'
            )
            if label:
                lines.append(
                    f'<text x="{cx:.0f}" y="{cy - 6}" text-anchor="middle" '
                    f'font-size="10" fill="#555">{escape(label[:44])}</text>'
                )
            if node.kind == "sense":
                offset += _width(child)
        return x, y

    place(tree, 0, 0)
    width = _width(tree) * COLUMN
    height = (bottom[0] + 1) * ROW + 20
    return (
        f'<svg class="plan" xmlns="http://www.w3.org/2000/svg" width="{width}" '
        f'height="{height}" viewBox="0 0 {width} {height}" role="img">'
        f"<title>{escape(title)}</title>" + "".join(lines) + "".join(boxes) + "</svg>"
    )
