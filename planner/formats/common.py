"""What the plan formats share: the error, the numbering of shared nodes, branch keys.

Shared sub-plans (a DAG) are written once: in JSON the first occurrence carries ``"id"`` and
later ones are ``{"ref": id}``; the text and Lisp forms label a shared node ``@id`` where it first
appears and write ``goto @id`` / ``(:goto id)`` where it recurs, so no format grows
exponentially when the plan does not. :func:`shared_nodes` gives those labels.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from planner.plan import (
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


#: Where a node read from a document goes on: the goal (``None``), :data:`FAIL`, or the
#: key of another :class:`Proto` (a node that may be read later in the document).
Link = None | FailNode | int


@dataclass(frozen=True, slots=True)
class Proto:
    """A plan node as a reader finds it: its successors named by key, not built yet.

    Attributes:
        action: the action's label.
        observes: the observed atoms of a sensing step; empty for an action step.
        links: ``(outcome, link)`` per branch of a sensing step; ``((), link)`` alone for
            an action step.
    """

    action: str
    observes: tuple[str, ...]
    links: tuple[tuple[Outcome, Link], ...]


def assemble(protos: Mapping[int, Proto], root: Link) -> Plan:
    """Build the plan whose first node is ``root``, each proto once (shared where linked twice).

    Iterative, children before parents: a document may describe a plan of any depth, and
    name a node before or after it describes it.

    Raises:
        PlanFormatError: for a link to no proto, a plan that loops back on itself, or a
            node the reader's checks refuse (no branch, a repeated branch).

    >>> p = {1: Proto("look c", ("ball c",), (((True,), 2), ((False,), None))),
    ...      2: Proto("pick c", (), (((), None),))}
    >>> assemble(p, 1).branches[0][1].action
    'pick c'
    >>> assemble({1: Proto("a", (), (((), 1),))}, 1)
    Traceback (most recent call last):
    ...
    planner.formats.common.PlanFormatError: the plan loops back to 'a'
    """
    built: dict[int, Node] = {}

    def plan_of(link: Link) -> Plan:
        return built[link] if isinstance(link, int) else link

    def kids(key: int) -> Iterator[int]:
        proto = protos.get(key)
        if proto is None:
            raise PlanFormatError(f"a step goes on to node {key}, which is not written")
        return (link for _, link in proto.links if isinstance(link, int))

    if not isinstance(root, int):
        return root
    open_: set[int] = {root}  # on the path from the root: met again, the plan loops
    stack: list[tuple[int, Iterator[int]]] = [(root, kids(root))]
    while stack:
        key, rest = stack[-1]
        child = next(rest, None)
        if child is None:
            stack.pop()
            open_.discard(key)
            proto = protos[key]
            try:
                built[key] = (
                    SenseNode(
                        proto.action,
                        proto.observes,
                        tuple((o, plan_of(link)) for o, link in proto.links),
                    )
                    if proto.observes
                    else ActionNode(proto.action, plan_of(proto.links[0][1]))
                )
            except ValueError as error:
                raise PlanFormatError(str(error)) from None
            continue
        if child in built:
            continue
        if child in open_:
            raise PlanFormatError(f"the plan loops back to {protos[child].action!r}")
        open_.add(child)
        stack.append((child, kids(child)))
    return built[root]


def action_label(text: str) -> str:
    """Return an action or atom label as plans hold it: lower case, single spaces.

    >>> action_label("  Move  R1 r2 ")
    'move r1 r2'
    """
    return " ".join(text.lower().split())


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
