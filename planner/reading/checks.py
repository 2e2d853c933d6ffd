"""Checks of PDDL text before unified-planning's reader sees it, each naming file and line.

The reader reports some defects in words that point elsewhere: an unknown ``:requirements``
keyword or a second ``:goal`` section come out as "Expected ')', found '('", an empty problem as
an error at the domain's first character. These checks find them first, on the s-expressions,
and say what is wrong and where. :func:`domain_mismatch` names a problem whose ``(:domain ...)``
differs from the domain's name (a warning: several public benchmark files have one).
"""

from __future__ import annotations

import re

from planner.sexpr import SExpr, strip_comments

#: The ``:requirements`` keywords unified-planning 1.3's PDDL reader accepts.
REQUIREMENTS = frozenset(
    """
    :strips :typing :negative-preconditions :disjunctive-preconditions :equality
    :existential-preconditions :universal-preconditions :quantified-preconditions
    :conditional-effects :fluents :numeric-fluents :adl :durative-actions
    :duration-inequalities :timed-initial-literals :timed-initial-effects :action-costs
    :hierarchy :method-preconditions :constraints :contingent :preferences :time
    :continuous-effects
    """.split()
)
#: Problem sections that may appear once.
_ONCE = (":domain", ":objects", ":init", ":goal", ":metric")


def line_of(text: str, pattern: str, nth: int = 1) -> int | None:
    r"""Return the line of the ``nth`` match of regex ``pattern`` in ``text`` (comments skipped).

    >>> line_of("(a\n (b)\n (b))", r"\(b\)", 2)
    3
    """
    found = list(re.finditer(pattern, strip_comments(text), re.IGNORECASE))
    if len(found) < nth:
        return None
    return strip_comments(text).count("\n", 0, found[nth - 1].start()) + 1


def at_line(line: int | None, message: str) -> str:
    """Return ``message`` prefixed by ``line N:`` when the line is known.

    >>> at_line(4, "bad"), at_line(None, "bad")
    ('line 4: bad', 'bad')
    """
    return message if line is None else f"line {line}: {message}"


def non_ascii(text: str) -> str | None:
    """Return where the text (comments aside) has a character no PDDL name may hold.

    unified-planning's reader takes names of ASCII letters, digits, ``-`` and ``_``
    (a letter first); any other character makes it report a section it expected.

    >>> non_ascii("(:objects café - cup) ; the comment may say né")
    "line 1: the name 'café' holds 'é'; a name is ASCII letters, digits, '-' and '_'"
    >>> non_ascii("(:objects cup)") is None
    True
    """
    stripped = strip_comments(text)
    found = re.search(r"[^\x00-\x7f]", stripped)
    if found is None:
        return None
    start = max(stripped.rfind(c, 0, found.start()) for c in " \t\n()") + 1
    token = re.match(r"[^\s()]*", stripped[start:])
    name = token.group(0) if token else found.group(0)
    line = stripped.count("\n", 0, found.start()) + 1
    return at_line(
        line,
        f"the name {name!r} holds {found.group(0)!r}; a name is ASCII letters, "
        "digits, '-' and '_'",
    )


def _define(exprs: list[SExpr], kind: str) -> list[SExpr] | None:
    for e in exprs:
        if isinstance(e, list) and e and e[0] == "define":
            head = e[1] if len(e) > 1 else None
            if isinstance(head, list) and head and head[0] == kind:
                return e
    return None


def domain_defect(text: str, exprs: list[SExpr]) -> str | None:
    """Return what is wrong with a domain's text (parsed as ``exprs``), or ``None``."""
    define = _define(exprs, "domain")
    if define is None:
        if not strip_comments(text).strip():
            return "the domain file is empty"
        return "no (define (domain ...)) form"
    odd = non_ascii(text)
    if odd is not None:
        return odd
    for section in define[2:]:
        if isinstance(section, list) and section and section[0] == ":requirements":
            for word in section[1:]:
                if isinstance(word, str) and word not in REQUIREMENTS:
                    line = line_of(text, re.escape(word) + r"(?![\w-])")
                    return at_line(line, f"unknown :requirements keyword {word!r}")
    seen: set[str] = set()
    for section in define[2:]:
        if isinstance(section, list) and len(section) > 1 and section[0] == ":action":
            name = section[1]
            if isinstance(name, str) and name in seen:
                pattern = r"\(\s*:action\s+" + re.escape(name) + r"(?![\w-])"
                return at_line(
                    line_of(text, pattern, 2), f"action {name!r} is defined twice"
                )
            if isinstance(name, str):
                seen.add(name)
    return None


def problem_defect(text: str, exprs: list[SExpr]) -> str | None:
    """Return what is wrong with a problem's text (parsed as ``exprs``), or ``None``."""
    define = _define(exprs, "problem")
    if define is None:
        if not strip_comments(text).strip():
            return "the problem file is empty"
        return "no (define (problem ...)) form"
    odd = non_ascii(text)
    if odd is not None:
        return odd
    heads = [s[0] for s in define[2:] if isinstance(s, list) and s]
    for key in _ONCE:
        if heads.count(key) > 1:
            line = line_of(text, r"\(\s*" + re.escape(key) + r"(?![\w-])", 2)
            return at_line(line, f"a second {key} section")
    return None


def domain_mismatch(
    domain_exprs: list[SExpr], problem_exprs: list[SExpr]
) -> str | None:
    """Return a warning if the problem names another domain than the domain's, else ``None``.

    >>> from planner.sexpr import parse_all
    >>> d = parse_all("(define (domain lamp))")
    >>> domain_mismatch(d, parse_all("(define (problem p) (:domain lamps))"))
    "the problem is for domain 'lamps', the domain file defines 'lamp'"
    >>> domain_mismatch(d, parse_all("(define (problem p) (:domain LAMP))")) is None
    True
    """
    domain = _define(domain_exprs, "domain")
    problem = _define(problem_exprs, "problem")
    if domain is None or problem is None:
        return None
    name = domain[1][1] if isinstance(domain[1], list) and len(domain[1]) > 1 else None
    wanted = next(
        (
            s[1]
            for s in problem[2:]
            if isinstance(s, list) and len(s) > 1 and s[0] == ":domain"
        ),
        None,
    )
    if isinstance(name, str) and isinstance(wanted, str) and name != wanted:
        return f"the problem is for domain {wanted!r}, the domain file defines {name!r}"
    return None
