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


#: The deepest PDDL text may nest its parentheses (the public benchmarks nest 7
#: deep). unified-planning's reader, which reads what the builder does not (and
#: tells a defect's place), recurses about fourteen frames a level and fails near
#: 70; the grounding and the search recurse per level of a formula too. A file
#: nested deeper is refused, naming the line, before it is read.
MAX_NESTING = 48


def parse_all(text: str, max_depth: int = MAX_NESTING) -> list[SExpr]:
    """Parse every top-level s-expression of ``text`` (comments removed).

    Iterative: text nested any depth is read, or refused, without recursing.

    Args:
        text: PDDL text.
        max_depth: The deepest the parentheses may nest.

    Returns:
        The top-level expressions; atoms are lower-cased strings.

    Raises:
        SExprError: on unbalanced parentheses, or nesting deeper than
            ``max_depth``, with the line where it shows.

    >>> parse_all("(define (Domain d))")
    [['define', ['domain', 'd']]]
    >>> parse_all("(a (b (c)))", max_depth=2)
    Traceback (most recent call last):
    ...
    planner.sexpr.SExprError: line 1: parentheses nest deeper than 2 levels (the most allowed)
    """
    stack: list[list[SExpr]] = [[]]
    opened_at: list[int] = []
    for line_no, line in enumerate(strip_comments(text).split("\n"), start=1):
        for token in _TOKEN.findall(line):
            if token == "(":
                if len(stack) > max_depth:
                    raise SExprError(
                        f"parentheses nest deeper than {max_depth} levels (the most "
                        "allowed)",
                        line_no,
                    )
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
