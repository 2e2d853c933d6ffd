"""A conditional plan as an indented text tree, for people; written and read back.

One step per line. A sensing step reads ``action  ? atom, atom`` and is followed by its
branches, ``if true:`` / ``if false:`` (one value per observed atom, ``true,false``) two
spaces in, each sub-plan four spaces in. A branch that ends reads ``(goal)``, a fail leaf
``(fail)``. A node with several parents is labelled ``@N:`` where it is written and is
``goto @N`` elsewhere. Indentation stops at :data:`MAX_LEVELS` sensing levels: a sub-plan
deeper than that is ``goto @N`` there and is written after the tree, as a section of its own
that starts ``@N:`` at the margin, so a plan thousands of sensing steps deep is as many
lines as it has steps, none wider than the bound. Written and read without recursion.

>>> from planner.plan import ActionNode, SenseNode
>>> plan = SenseNode("look c", ("ball c",), (((True,), ActionNode("pick c", None)),
...                                          ((False,), None)))
>>> print(to_tree(plan))
look c  ? ball c
  if true:
    pick c
    (goal)
  if false:
    (goal)
>>> to_tree(from_tree(to_tree(plan))) == to_tree(plan)
True
"""

from __future__ import annotations

import functools
import itertools
import re
from collections import deque

from planner.formats.common import (
    Link,
    PlanFormatError,
    Proto,
    action_label,
    assemble,
    outcome_key,
    parse_outcome_key,
    shared_nodes,
)
from planner.plan import FAIL, ActionNode, FailNode, Node, Plan

#: Sensing levels a tree indents before a deeper sub-plan continues in a section of its own.
MAX_LEVELS = 16
#: The tree of the empty plan (``None``), which claims nothing.
EMPTY = "(empty plan)"
_SENSES = "  ? "
_LINE = re.compile(r"(?P<indent> *)(?:@(?P<tag>\d+): )?(?P<body>\S.*?)\s*\Z")


def to_tree(plan: Plan) -> str:
    """Return a readable indented tree of ``plan``; see the module docstring.

    The empty plan (``None``) reads ``(empty plan)``, which claims nothing: it is also what
    an unsolved result holds.

    >>> print(to_tree(ActionNode("open c", None)))
    open c
    (goal)
    >>> to_tree(None)
    '(empty plan)'
    """
    if plan is None:
        return EMPTY
    labels = shared_nodes(plan)
    tags = itertools.count(max(labels.values(), default=0) + 1)
    placed: set[int] = set()  # nodes written, or waiting in ``sections``
    sections: deque[Node] = deque()
    lines: list[str] = []
    # (line, None, 0) writes a line; (None, plan, level) writes a sub-plan at ``level``.
    stack: list[tuple[str | None, Plan, int]] = []
    first = True
    while first or sections:
        root: Plan = plan if first else sections.popleft()
        if not first:
            lines.append("")
        first = False
        stack.append((None, root, 0))
        section_root = True
        while stack:
            line, node, level = stack.pop()
            if line is not None:
                lines.append(line)
                continue
            indent = "    " * level
            while True:
                if node is None:
                    lines.append(f"{indent}(goal)")
                    break
                if isinstance(node, FailNode):
                    lines.append(f"{indent}(fail)")
                    break
                if not section_root and (id(node) in placed or level > MAX_LEVELS):
                    if id(node) not in placed:  # too deep here: a section of its own
                        labels[id(node)] = next(tags)
                        placed.add(id(node))
                        sections.append(node)
                    lines.append(f"{indent}goto @{labels[id(node)]}")
                    break
                section_root = False
                placed.add(id(node))
                tag = labels.get(id(node))
                prefix = f"@{tag}: " if tag is not None else ""
                if isinstance(node, ActionNode):
                    lines.append(f"{indent}{prefix}{node.action}")
                    node = node.next
                    continue
                lines.append(
                    f"{indent}{prefix}{node.action}{_SENSES}{', '.join(node.observes)}"
                )
                for outcome, child in reversed(node.branches):
                    stack.append((None, child, level + 1))
                    stack.append((f"{indent}  if {outcome_key(outcome)}:", None, 0))
                break
    return "\n".join(lines)


def from_tree(text: str) -> Plan:
    """Return the plan written in ``text`` by :func:`to_tree`.

    Raises:
        PlanFormatError: for text that is not such a tree (naming the line), a ``goto``
            to no label, a section nothing goes to, or a plan that loops.
    """
    if text.strip() == EMPTY:
        return None
    reader = _TreeReader()
    for number, raw in enumerate(text.split("\n"), start=1):
        if raw.strip():
            reader.line(number, raw)
    return reader.plan()


#: A place waiting for a sub-plan: (its indentation, the step whose link it is or None
#: for a section's first step, the link's index); a sensing step waiting for its
#: branches is (its indentation, its key, -1).
_Slot = tuple[int, int | None, int]


class _TreeReader:
    """The lines of a tree, read one by one into steps (:class:`Proto`) and their links."""

    def __init__(self) -> None:
        self.actions: dict[int, tuple[str, tuple[str, ...]]] = {}  # key -> step
        self.links: dict[int, list[Link]] = {}
        self.outcomes: dict[int, list[tuple[bool, ...]]] = {}
        self.labels: dict[str, int] = {}
        self.gotos: dict[int, str] = {}  # link key of a goto (negative) -> its label
        self.sections: list[tuple[str, int]] = []  # (label, line) after the tree
        self.slots: list[_Slot] = []  # innermost last
        self.root: Link = None
        self.started = False

    def line(self, number: int, raw: str) -> None:
        """Read one line that is not blank."""
        match = _LINE.match(raw)
        assert match is not None  # every line with a character matches
        indent, tag, body = len(match["indent"]), match["tag"], match["body"]
        bad = functools.partial(_bad, number, raw)
        while self.slots and self.slots[-1][2] == -1:  # another branch, or done
            s_indent, s_key, _ = self.slots[-1]
            if indent == s_indent + 2 and body.startswith("if ") and body.endswith(":"):
                if tag is not None:
                    raise bad("a label on a branch")
                self._branch(s_indent, s_key, body, bad)
                return
            if s_key is not None and not self.outcomes[s_key]:
                raise bad("a sensing step without an 'if' branch before")
            self.slots.pop()
        if not self.slots:  # the tree, or a section of its own after it
            if indent != 0:
                raise bad("a step indented where a section starts")
            if self.started:
                if tag is None:
                    raise bad("a section after the tree that has no @N: label")
                self.sections.append((tag, number))
            self.started = True
            self.slots.append((0, None, 0))
        slot = self.slots.pop()
        if indent != slot[0]:
            raise bad(f"indented {indent} spaces where {slot[0]} are due")
        if body.startswith("if "):
            raise bad("an 'if' branch where a step is due")
        leaf = _leaf(body)
        if leaf is None:
            self._step(slot, indent, tag, body, bad)
            return
        if tag is not None:
            raise bad("a label on a leaf")
        kind, label = leaf
        if kind == "goto":
            key = -1 - len(self.gotos)
            self.gotos[key] = label
            self._fill(slot, key)
        else:
            self._fill(slot, None if kind == "goal" else FAIL)

    def _branch(self, indent: int, key: int | None, body: str, bad) -> None:  # type: ignore[no-untyped-def]
        """Read ``if outcome:`` of the sensing step ``key``; its sub-plan is due next."""
        assert key is not None
        try:
            outcome = parse_outcome_key(body[3:-1].strip())
        except PlanFormatError as error:
            raise bad(str(error)) from None
        self.outcomes[key].append(outcome)
        self.links[key].append(None)
        self.slots.append((indent + 4, key, len(self.links[key]) - 1))

    def _step(self, slot: _Slot, indent: int, tag: str | None, body: str, bad) -> None:  # type: ignore[no-untyped-def]
        """Read an action or a sensing step into ``slot``."""
        action, senses, observed = body.partition(_SENSES)
        key = len(self.actions)
        atoms = tuple(action_label(a) for a in observed.split(",")) if senses else ()
        if not all(atoms):
            raise bad("a sensing step with an empty observed atom")
        self.actions[key] = (action_label(action), atoms)
        if tag is not None:
            if tag in self.labels:
                raise bad(f"label @{tag} written twice")
            self.labels[tag] = key
        self._fill(slot, key)
        self.links[key] = []
        self.outcomes[key] = []
        if senses:
            self.slots.append((indent, key, -1))
        else:
            self.links[key].append(None)
            self.slots.append((indent, key, 0))

    def _fill(self, slot: _Slot, link: Link) -> None:
        _, key, index = slot
        if key is not None:
            self.links[key][index] = link
        elif not self.sections:  # the tree's first step (a section's has its label)
            self.root = link

    def plan(self) -> Plan:
        """Return the plan of the lines read."""
        while self.slots and self.slots[-1][2] == -1:
            key = self.slots.pop()[1]
            if key is not None and not self.outcomes[key]:
                raise PlanFormatError(
                    "the tree ends at a sensing step without branches"
                )
        if self.slots or not self.started:
            raise PlanFormatError("the tree ends without (goal), (fail) or a goto")
        for tag in self.gotos.values():
            if tag not in self.labels:
                raise PlanFormatError(f"goto @{tag} names no label")

        def target(link: Link) -> Link:
            if isinstance(link, int) and link < 0:
                return self.labels[self.gotos[link]]
            return link

        protos = {
            key: Proto(
                action,
                atoms,
                tuple(
                    zip(
                        self.outcomes[key] if atoms else [()],
                        (target(link) for link in self.links[key]),
                        strict=True,
                    )
                ),
            )
            for key, (action, atoms) in self.actions.items()
        }
        root = target(self.root)
        plan = assemble(protos, root)
        reached = _reached(protos, root)
        for tag, number in self.sections:
            if self.labels[tag] not in reached:
                raise PlanFormatError(f"line {number}: nothing goes to section @{tag}")
        return plan


def _bad(number: int, line: str, why: str) -> PlanFormatError:
    """Return the error of line ``number`` of a tree: why it is not a plan's line."""
    return PlanFormatError(f"line {number}: {why}: {line.strip()!r}")


def _leaf(body: str) -> tuple[str, str] | None:
    """Return ``("goal", "")``, ``("fail", "")``, ``("goto", label)``, or ``None`` for a step."""
    if body in ("(goal)", "(fail)"):
        return body[1:-1], ""
    if body.startswith("goto @") and body[6:].isdigit():
        return "goto", body[6:]
    return None


def _reached(protos: dict[int, Proto], root: Link) -> set[int]:
    """Return the keys of the protos a walk from ``root`` reaches."""
    seen: set[int] = set()
    stack = [root] if isinstance(root, int) else []
    while stack:
        key = stack.pop()
        if key in seen:
            continue
        seen.add(key)
        stack.extend(link for _, link in protos[key].links if isinstance(link, int))
    return seen
