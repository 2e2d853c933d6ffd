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

from planner.formats.common import (
    Link,
    PlanFormatError,
    Proto,
    assemble,
    shared_nodes,
    shown,
)
from planner.plan import FAIL, FailNode, Plan, SenseNode
from planner.sexpr import SExpr, SExprError, parse_all


def to_lisp(plan: Plan) -> str:
    """Return ``plan`` in the Lisp-like form of the seed paper (Section 4.1).

    Written without recursion: a plan of any depth.

    >>> to_lisp(SenseNode("observe c", ("white-label c",), (((True,), None),)))
    '((observe c) (if ((white-label c . true)) (:success)))'
    """
    labels = shared_nodes(plan)
    seen: set[int] = set()
    out: list[str] = []
    # A text to write, or a sub-plan to write in its place (in the order a recursive
    # writer meets them, so a shared node is written whole where it is first met).
    stack: list[str | tuple[Plan]] = [(plan,)]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        (node,) = item
        if node is None:
            out.append("(:success)")
            continue
        if isinstance(node, FailNode):
            out.append("(:fail)")
            continue
        items: list[str] = []
        later: list[str | tuple[Plan]] = []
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
            if not isinstance(node, SenseNode):
                node = node.next
                if node is None:
                    items.append("(:success)")
                continue
            for outcome, child in node.branches:
                facts = " ".join(
                    f"({atom} . {'true' if v else 'false'})"
                    for atom, v in zip(node.observes, outcome, strict=True)
                )
                later += [f" (if ({facts}) ", (child,), ")"]
            break
        out.append("(" + " ".join(items))
        stack.append(")")
        stack.extend(reversed(later))
    return "".join(out)


_LEAVES: dict[str, Link] = {":success": None, ":fail": FAIL}


def from_lisp(text: str) -> Plan:
    """Return the plan written in ``text``.

    Read without recursion: a plan of any depth. A ``(:goto N)`` names a label written
    before it.

    Raises:
        PlanFormatError: for text that is not a plan in this form.
    """
    try:
        exprs = parse_all(text, max_depth=text.count("(") + 1)
    except SExprError as error:
        raise PlanFormatError(f"not a Lisp plan: {error}") from None
    if len(exprs) != 1 or not isinstance(exprs[0], list):
        raise PlanFormatError("a Lisp plan is one parenthesised list of steps")
    return _Reader().read(exprs[0])


class _Reader:
    """The steps of a Lisp plan as protos, sub-plans in the order they are written."""

    def __init__(self) -> None:
        self.protos: dict[int, Proto] = {}
        self.labelled: dict[str, int] = {}

    def read(self, expr: SExpr) -> Plan:
        """Return the plan of the whole list ``expr``."""
        root: list[Link] = [None]
        # (sub-plan expression, where its link goes: a proto's branch list and index)
        todo: list[tuple[SExpr, list[Link], int]] = [(expr, root, 0)]
        branches: dict[int, tuple[str, tuple[str, ...], list, list[Link]]] = {}
        while todo:
            sub, slots, index = todo.pop()
            slots[index] = self.seq(sub, branches, todo)
        for key, (action, observes, outcomes, links) in branches.items():
            self.protos[key] = Proto(
                action, observes, tuple(zip(outcomes, links, strict=True))
            )
        return assemble(self.protos, root[0])

    def seq(self, expr: SExpr, branches: dict, todo: list) -> Link:  # type: ignore[type-arg]
        """Read one sub-plan: a leaf keyword, or a list of steps; return its first link.

        The sub-plans of its last step's branches go on ``todo``, first one on top.
        """
        if isinstance(expr, list) and len(expr) == 1 and isinstance(expr[0], str):
            if expr[0] in _LEAVES:
                return _LEAVES[expr[0]]
        if not isinstance(expr, list) or not all(
            isinstance(e, list) and e for e in expr
        ):
            raise PlanFormatError(
                f"a sub-plan must be a list of steps, not {shown(expr)}"
            )
        keys: list[int] = []
        tail: Link = None
        ended = False
        label: str | None = None
        sensing: list[list[SExpr]] = []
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
                key = len(self.protos) + len(branches)
                while (
                    i < len(expr) and isinstance(expr[i], list) and expr[i][0] == "if"
                ):
                    sensing.append(expr[i])  # type: ignore[arg-type]
                    i += 1
                action = " ".join(item)  # type: ignore[arg-type]
                if sensing:
                    branches[key] = (action, (), [], [])
                else:
                    self.protos[key] = Proto(action, (), (((), None),))
                keys.append(key)
                if label is not None:
                    self.labelled[label] = key
                label = None
                ended = bool(sensing)  # a sensing step's branches end the list
        if i < len(expr):
            raise PlanFormatError(
                f"steps after the end of a sub-plan: {shown(expr[i])}"
            )
        if not ended:
            raise PlanFormatError(
                "a sub-plan ends without (:success), (:fail) or a branch"
            )
        for key, after in zip(keys, [*keys[1:], tail][: len(keys)], strict=True):
            if key not in branches:
                self.protos[key] = Proto(self.protos[key].action, (), (((), after),))
        if sensing:
            self._branches(keys[-1], sensing, branches, todo)
        return keys[0] if keys else tail

    def _branches(
        self,
        key: int,
        sensing: list[list[SExpr]],
        branches: dict,
        todo: list,  # type: ignore[type-arg]
    ) -> None:
        """Read a sensing step's ``(if (facts) sub-plan)`` branches, in order."""
        action, _, outcomes, links = branches[key]
        observes: tuple[str, ...] | None = None
        subs = []
        for branch in sensing:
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
            outcomes.append(tuple(values))
            links.append(None)
            subs.append(branch[2])
        assert observes is not None
        branches[key] = (action, observes, outcomes, links)
        todo.extend((subs[j], links, j) for j in reversed(range(len(subs))))
