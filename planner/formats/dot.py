"""A conditional plan as a Graphviz digraph, one node per distinct plan node; and back.

An action step is a box labelled with the action; a sensing step a diamond labelled
``action  ? atom, atom`` (what it observes), its edges labelled with the outcome
(``true``, ``false``, ``true,false``). The goal and the fail leaf are the nodes ``goal`` and
``fail``, the first step is the one ``start`` points to (no ``start``: the empty plan). The
graph is flat, one line per node and per edge, so it is written and read at any depth.

>>> from planner.plan import SenseNode
>>> plan = SenseNode("look c", ("ball c",), (((True,), ActionNode("pick c", None)),
...                                          ((False,), None)))
>>> to_dot(from_dot(to_dot(plan))) == to_dot(plan)
True
"""

from __future__ import annotations

import re

from planner.formats.common import (
    Link,
    PlanFormatError,
    Proto,
    action_label,
    assemble,
    outcome_key,
    parse_outcome_key,
)
from planner.plan import FAIL, ActionNode, FailNode, Plan, iter_nodes

_SENSES = "  ? "
_HEAD = re.compile(r'digraph "(?:[^"\\]|\\.)*" \{\Z')
_FIXED = (
    "node [shape=box, fontname=Helvetica];",
    'goal [label="goal", shape=doublecircle];',
    'fail [label="fail", shape=octagon];',
)
_NODE = re.compile(r'n(\d+) \[label="((?:[^"\\]|\\.)*)", shape=(box|diamond)\];\Z')
_EDGE = re.compile(r'n(\d+) -> (n\d+|goal|fail)(?: \[label="([^"]*)"\])?;\Z')
_START = re.compile(r"start \[shape=point\]; start -> (n\d+|goal|fail);\Z")


def to_dot(plan: Plan, name: str = "plan") -> str:
    """Return ``plan`` as a Graphviz digraph; see the module docstring."""
    index = {id(n): i for i, n in enumerate(iter_nodes(plan))}
    lines = [f'digraph "{_quoted(name)}" {{', *(f"  {line}" for line in _FIXED)]
    for node in iter_nodes(plan):
        i = index[id(node)]
        if isinstance(node, ActionNode):
            lines.append(f'  n{i} [label="{_quoted(node.action)}", shape=box];')
            lines.append(f"  n{i} -> {_target(node.next, index)};")
            continue
        label = _quoted(f"{node.action}{_SENSES}{', '.join(node.observes)}")
        lines.append(f'  n{i} [label="{label}", shape=diamond];')
        for outcome, child in node.branches:
            target = _target(child, index)
            lines.append(f'  n{i} -> {target} [label="{outcome_key(outcome)}"];')
    if plan is not None:
        lines.append(f"  start [shape=point]; start -> {_target(plan, index)};")
    lines.append("}")
    return "\n".join(lines)


def from_dot(text: str) -> Plan:
    """Return the plan of a digraph :func:`to_dot` wrote.

    Raises:
        PlanFormatError: for a line :func:`to_dot` does not write (named by number), an
            edge from or to a node not declared, or a plan that loops.
    """
    lines = [(n, line.strip()) for n, line in enumerate(text.split("\n"), 1)]
    lines = [(n, line) for n, line in lines if line]
    if not lines or not _HEAD.match(lines[0][1]):
        raise PlanFormatError('a plan digraph starts with: digraph "name" {')
    if lines[-1][1] != "}" or len(lines) < 2:
        raise PlanFormatError("a plan digraph ends with }")
    nodes: dict[int, tuple[str, tuple[str, ...]]] = {}
    edges: dict[int, list[tuple[tuple[bool, ...], Link]]] = {}
    root: Link = None
    for number, line in lines[1:-1]:
        if line in _FIXED:
            continue
        found = _NODE.match(line)
        if found:
            key = int(found[1])
            if key in nodes:
                raise PlanFormatError(f"line {number}: node n{key} declared twice")
            label = found[2].replace('\\"', '"')
            action, senses, observed = label.partition(_SENSES)
            sensing = found[3] == "diamond"
            if sensing != bool(senses):
                raise PlanFormatError(
                    f"line {number}: a {'diamond' if sensing else 'box'} is labelled "
                    "as a" + ("n action" if sensing else " sensing step")
                )
            atoms = (
                tuple(action_label(a) for a in observed.split(",")) if senses else ()
            )
            nodes[key] = (action_label(action), atoms)
            edges.setdefault(key, [])
            continue
        found = _EDGE.match(line)
        if found:
            key = int(found[1])
            if key not in nodes:
                raise PlanFormatError(f"line {number}: an edge from n{key} before it")
            outcome = () if found[3] is None else parse_outcome_key(found[3])
            if bool(outcome) != bool(nodes[key][1]):
                raise PlanFormatError(
                    f"line {number}: an outcome label belongs to the edges of a "
                    "sensing step, and only there"
                )
            edges[key].append((outcome, _link(found[2])))
            continue
        found = _START.match(line)
        if found:
            root = _link(found[1])
            continue
        raise PlanFormatError(f"line {number}: not a line of a plan digraph: {line!r}")
    protos = {}
    for key, (action, atoms) in nodes.items():
        links = tuple(edges[key])
        if not atoms and len(links) != 1:
            raise PlanFormatError(f"action step n{key} has {len(links)} edges, not one")
        protos[key] = Proto(action, atoms, links)
    return assemble(protos, root)


def _link(name: str) -> Link:
    if name == "goal":
        return None
    if name == "fail":
        return FAIL
    return int(name[1:])


def _quoted(text: str) -> str:
    return text.replace('"', r"\"")


def _target(plan: Plan, index: dict[int, int]) -> str:
    if plan is None:
        return "goal"
    if isinstance(plan, FailNode):
        return "fail"
    return f"n{index[id(plan)]}"
