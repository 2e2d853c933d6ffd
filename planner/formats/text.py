"""Write a conditional plan for people: an indented text tree, or a Graphviz digraph."""

from __future__ import annotations

from planner.formats.common import outcome_key, shared_nodes
from planner.plan import ActionNode, FailNode, Plan, iter_nodes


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
    labels = shared_nodes(plan)
    seen: set[int] = set()
    lines: list[str] = []
    # Depth first with a stack (a plan thousands of sensing steps deep is written
    # without recursing): a line to write, or a sub-plan and its indent.
    stack: list[str | tuple[Plan, str]] = [(plan, "")]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            lines.append(item)
            continue
        node, indent = item
        while True:
            if node is None:
                lines.append(f"{indent}(goal)")
                break
            if isinstance(node, FailNode):
                lines.append(f"{indent}(fail)")
                break
            tag = labels.get(id(node))
            if tag is not None and id(node) in seen:
                lines.append(f"{indent}goto @{tag}")
                break
            seen.add(id(node))
            prefix = f"@{tag}: " if tag is not None else ""
            if isinstance(node, ActionNode):
                lines.append(f"{indent}{prefix}{node.action}")
                node = node.next
                continue
            lines.append(f"{indent}{prefix}{node.action}  ? {', '.join(node.observes)}")
            pending: list[str | tuple[Plan, str]] = []
            for outcome, child in node.branches:
                pending += [
                    f"{indent}  if {outcome_key(outcome)}:",
                    (child, indent + "    "),
                ]
            stack.extend(reversed(pending))
            break
    return "\n".join(lines)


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
