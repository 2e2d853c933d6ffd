"""A small s-expression reader/writer for PDDL text, with line numbers for errors."""

from __future__ import annotations

import re
from dataclasses import dataclass

SExpr = str | list["SExpr"]

_TOKEN = re.compile(r"\(|\)|[^\s()]+")


@dataclass(frozen=True, slots=True)
class SExprError(ValueError):
    """Malformed s-expression text: unbalanced parentheses and the like."""

    message: str
    line: int

    def __str__(self) -> str:
        return f"line {self.line}: {self.message}"


def strip_comments(text: str) -> str:
    r"""Remove ``;`` comments, keeping line breaks so line numbers stay valid.

    >>> strip_comments("(a ; note\n b)")
    '(a \n b)'
    """
    return "\n".join(line.split(";", 1)[0] for line in text.split("\n"))


def parse_all(text: str) -> list[SExpr]:
    """Parse every top-level s-expression of ``text`` (comments removed).

    Args:
        text: PDDL text.

    Returns:
        The top-level expressions; atoms are lower-cased strings.

    Raises:
        SExprError: on unbalanced parentheses, with the line where it shows.

    >>> parse_all("(define (Domain d))")
    [['define', ['domain', 'd']]]
    """
    stack: list[list[SExpr]] = [[]]
    opened_at: list[int] = []
    for line_no, line in enumerate(strip_comments(text).split("\n"), start=1):
        for token in _TOKEN.findall(line):
            if token == "(":
                stack.append([])
                opened_at.append(line_no)
            elif token == ")":
                if len(stack) == 1:
                    raise SExprError("unexpected ')'", line_no)
                done = stack.pop()
                opened_at.pop()
                stack[-1].append(done)
            else:
                stack[-1].append(token.lower())
    if len(stack) > 1:
        raise SExprError("'(' is never closed", opened_at[-1])
    return stack[0]


def to_text(expr: SExpr, indent: int = 0) -> str:
    """Write ``expr`` back as PDDL text, one sub-expression of a section per line.

    >>> to_text(['and', ['at', 'x'], ['not', ['at', 'y']]])
    '(and (at x) (not (at y)))'
    """
    if isinstance(expr, str):
        return expr
    inner = " ".join(to_text(e, indent + 1) for e in expr)
    text = f"({inner})"
    if len(text) <= 100 or indent > 1:
        return text
    pad = "\n" + "  " * (indent + 1)
    return "(" + pad.join(to_text(e, indent + 1) for e in expr) + ")"
