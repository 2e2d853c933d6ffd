"""A conditional plan in the seed paper's Lisp form, written and read back.

The form (Coradeschi & Saffiotti, Section 4.1) is a list of steps: ``(action args)`` items, a
sensing action followed by its ``(if ((atom . value) ...) sub-plan)`` branches, and a final
``(:success)``, ``(:fail)`` or ``(:goto N)``; ``(:label N)`` before a step names a node that a
later ``(:goto N)`` shares. A whole sub-plan may be ``(:success)`` or ``(:fail)`` alone.

>>> text = ("((gonear c) (observe c) (if ((white-label c . true)) (:success)) "
...         "(if ((white-label c . false)) (:fail)))")
>>> to_lisp(from_lisp(text)) == text
True
"""

from __future__ import annotations

from planner.formats.common import PlanFormatError, shared_nodes, shown
from planner.plan import FAIL, ActionNode, FailNode, Node, Plan, SenseNode
from planner.sexpr import SExpr, SExprError, parse_all


def to_lisp(plan: Plan) -> str:
    """Return ``plan`` in the Lisp-like form of the seed paper (Section 4.1).

    >>> to_lisp(SenseNode("observe c", ("white-label c",), (((True,), None),)))
    '((observe c) (if ((white-label c . true)) (:success)))'
    """
    labels = shared_nodes(plan)
    seen: set[int] = set()
    out: list[str] = []
    # Depth first with a stack (a plan thousands of sensing steps deep is written
    # without recursing): text to write, or a sub-plan to write there.
    stack: list[str | Plan] = [plan]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        node = item
        if node is None:
            out.append("(:success)")
            continue
        if isinstance(node, FailNode):
            out.append("(:fail)")
            continue
        items: list[list[str | Plan]] = []
        while node is not None:
            if isinstance(node, FailNode):
                items.append(["(:fail)"])
                break
            tag = labels.get(id(node))
            if tag is not None:
                if id(node) in seen:
                    items.append([f"(:goto {tag})"])
                    break
                seen.add(id(node))
                items.append([f"(:label {tag})"])
            items.append([f"({node.action})"])
            if isinstance(node, ActionNode):
                node = node.next
                if node is None:
                    items.append(["(:success)"])
                continue
            for outcome, child in node.branches:
                facts = " ".join(
                    f"({atom} . {'true' if v else 'false'})"
                    for atom, v in zip(node.observes, outcome, strict=True)
                )
                items.append([f"(if ({facts}) ", child, ")"])
            break
        pieces: list[str | Plan] = ["("]
        for i, parts in enumerate(items):
            pieces += ([" "] if i else []) + parts
        pieces.append(")")
        stack.extend(reversed(pieces))
    return "".join(out)


_LEAVES: dict[str, Plan] = {":success": None, ":fail": FAIL}

#: The deepest a Lisp plan nests its parentheses (a sensing step's branches are
#: two levels below it, so about 100 sensing steps in a row); the reader recurses
#: once per branch. A deeper plan is written and read as JSON, at any depth.
MAX_DEPTH = 200


def from_lisp(text: str) -> Plan:
    """Return the plan written in ``text``.

    Raises:
        PlanFormatError: for text that is not a plan in this form, or that nests
            deeper than :data:`MAX_DEPTH`.
    """
    try:
        exprs = parse_all(text, max_depth=MAX_DEPTH)
    except SExprError as error:
        raise PlanFormatError(f"not a Lisp plan: {error}") from None
    if len(exprs) != 1 or not isinstance(exprs[0], list):
        raise PlanFormatError("a Lisp plan is one parenthesised list of steps")
    return _Reader().seq(exprs[0])


class _Reader:
    def __init__(self) -> None:
        self.labelled: dict[str, Node] = {}

    def seq(self, expr: SExpr) -> Plan:
        """Read one sub-plan: a leaf keyword, or a list of steps."""
        if isinstance(expr, list) and len(expr) == 1 and isinstance(expr[0], str):
            if expr[0] in _LEAVES:
                return _LEAVES[expr[0]]
        if not isinstance(expr, list) or not all(
            isinstance(e, list) and e for e in expr
        ):
            raise PlanFormatError(
                f"a sub-plan must be a list of steps, not {shown(expr)}"
            )
        steps: list[tuple[str | None, str, list[list[SExpr]]]] = []
        label: str | None = None
        tail: Plan = None
        ended = False
        i = 0
        while i < len(expr) and not ended:
            item = expr[i]
            assert isinstance(item, list)
            head = item[0]
            i += 1
            if head == ":label" and len(item) == 2 and isinstance(item[1], str):
                label = item[1]
                continue
            if head == ":goto" and len(item) == 2 and isinstance(item[1], str):
                if item[1] not in self.labelled:
                    raise PlanFormatError(f"(:goto {item[1]}) names no earlier label")
                tail, ended = self.labelled[item[1]], True
            elif isinstance(head, str) and head in _LEAVES and len(item) == 1:
                tail, ended = _LEAVES[head], True
            elif head == "if" or not all(isinstance(a, str) for a in item):
                raise PlanFormatError(
                    f"a step must be (action args...), not {shown(item)}"
                )
            else:
                branches: list[list[SExpr]] = []
                while (
                    i < len(expr) and isinstance(expr[i], list) and expr[i][0] == "if"
                ):
                    branches.append(expr[i])  # type: ignore[arg-type]
                    i += 1
                steps.append((label, " ".join(item), branches))  # type: ignore[arg-type]
                label = None
                ended = bool(branches)  # a sensing step's branches end the list
        if i < len(expr):
            raise PlanFormatError(
                f"steps after the end of a sub-plan: {shown(expr[i])}"
            )
        if not ended:
            raise PlanFormatError(
                "a sub-plan ends without (:success), (:fail) or a branch"
            )
        node = tail
        for label, action, branches in reversed(steps):
            try:
                node = (
                    self.sense(action, branches)
                    if branches
                    else ActionNode(action, node)
                )
            except ValueError as error:
                raise PlanFormatError(str(error)) from None
            if label is not None:
                self.labelled[label] = node
        return node

    def sense(self, action: str, branches: list[list[SExpr]]) -> SenseNode:
        """Read a sensing step's ``(if (facts) sub-plan)`` branches, in order."""
        observes: tuple[str, ...] | None = None
        out = []
        for branch in branches:
            if len(branch) != 3 or not isinstance(branch[1], list):
                raise PlanFormatError(
                    f"a branch must be (if (facts) plan): {shown(branch)}"
                )
            atoms, values = [], []
            for fact in branch[1]:
                ok = isinstance(fact, list) and len(fact) >= 3 and fact[-2] == "."
                if not ok or fact[-1] not in ("true", "false"):  # type: ignore[index]
                    raise PlanFormatError(
                        f"a fact must be (atom . true|false): {shown(fact)}"
                    )
                atoms.append(" ".join(fact[:-2]))  # type: ignore[arg-type,index]
                values.append(fact[-1] == "true")  # type: ignore[index]
            if observes is None:
                observes = tuple(atoms)
            elif tuple(atoms) != observes:
                raise PlanFormatError(f"the branches of {action!r} observe other atoms")
            out.append((tuple(values), self.seq(branch[2])))
        assert observes is not None
        return SenseNode(action, observes, tuple(out))
