"""Read classical and contingent PDDL, including the CLG / K-replanner dialect as distributed.

unified-planning's reader wants ``:contingent`` among the requirements, the domain sections in
a fixed order, ``:parameters`` on every action, every type declared, and no ``(:hidden ...)``
forms. The public benchmark files break each of these rules, so :func:`normalise_domain` and
:func:`normalise_problem` rewrite the text (never the files) before it reaches the reader.
Text that already suits the reader is parsed unchanged, so the reader's line numbers stay true.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from planner.grounding.lifted import LiftedProblem
from planner.reading.checks import (
    at_line,
    domain_defect,
    domain_mismatch,
    line_of,
    problem_defect,
)
from planner.reading.files import FileTextError, read_text
from planner.reading.lifted_builder import build_lifted
from planner.sexpr import SExpr, SExprError, parse_all, to_text

if TYPE_CHECKING:
    from unified_planning.environment import Environment
    from unified_planning.model import Problem

_DOMAIN_ORDER = (":requirements", ":types", ":constants", ":predicates", ":functions")
_CONTINGENT_WORDS = (":observe", "oneof", "unknown")


class PddlError(ValueError):
    """PDDL that cannot be read: names the file and, where known, the line.

    Not a frozen dataclass: Python writes ``__traceback__`` into every exception it
    propagates (through a ``with`` block, for one), which a frozen instance refuses.

    Args:
        path: the file at fault.
        message: what is wrong, one line (it may start with ``line N:``).
    """

    def __init__(self, path: str, message: str) -> None:
        super().__init__(path, message)
        self.path = path
        self.message = message

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


def _head(expr: SExpr) -> str | None:
    if isinstance(expr, list) and expr and isinstance(expr[0], str):
        return expr[0]
    return None


def _contains(expr: SExpr, words: tuple[str, ...]) -> bool:
    if isinstance(expr, str):
        return expr in words
    return any(_contains(e, words) for e in expr)


def _typed_names(items: list[SExpr]) -> tuple[set[str], set[str]]:
    """Split a typed list ``a b - t c - u`` into (names, type names)."""
    names: set[str] = set()
    types: set[str] = set()
    expect_type = False
    for item in items:
        if not isinstance(item, str):
            if expect_type and _head(item) == "either":
                types.update(t for t in item[1:] if isinstance(t, str))
            expect_type = False
            continue
        if item == "-":
            expect_type = True
        elif expect_type:
            types.add(item)
            expect_type = False
        else:
            names.add(item)
    return names, types


def _used_types(expr: SExpr) -> set[str]:
    """Collect every type named after a ``-`` anywhere in ``expr``."""
    if isinstance(expr, str):
        return set()
    found: set[str] = set()
    for i, item in enumerate(expr):
        if item == "-" and i + 1 < len(expr):
            nxt = expr[i + 1]
            if isinstance(nxt, str):
                found.add(nxt)
            elif _head(nxt) == "either":
                found.update(t for t in nxt[1:] if isinstance(t, str))
        elif isinstance(item, list):
            found |= _used_types(item)
    return found


def normalise_domain(text: str) -> tuple[str, bool]:
    """Rewrite a domain into the reader's dialect.

    Args:
        text: the domain's PDDL text.

    Returns:
        The text to read and whether it was rewritten (``False``: unchanged).

    Raises:
        SExprError: if the parentheses do not balance.
    """
    exprs = parse_all(text)
    define = next((e for e in exprs if _head(e) == "define"), None)
    if not isinstance(define, list):
        return text, False
    body = define[1:]
    name = [e for e in body if _head(e) == "domain"]
    sections = {h: e for e in body if (h := _head(e)) in _DOMAIN_ORDER}
    actions = [
        e for e in body if _head(e) not in _DOMAIN_ORDER and _head(e) != "domain"
    ]
    changed = False
    contingent = _contains(define, _CONTINGENT_WORDS)
    requirements = sections.get(":requirements", [":requirements"])
    assert isinstance(requirements, list)
    if contingent and ":contingent" not in requirements:
        requirements = [*requirements, ":contingent"]
        changed = True
    if ":typing" not in requirements and ":types" in sections:
        requirements = [*requirements, ":typing"]
        changed = True
    if len(requirements) > 1:
        sections[":requirements"] = requirements
    declared_names, declared_parents = _typed_names(
        list(sections.get(":types", []))[1:]
    )
    missing = sorted(
        _used_types(define) - declared_names - declared_parents - {"object"}
    )
    if missing:
        types = list(sections.get(":types", [":types"]))
        sections[":types"] = [*types, *missing]
        changed = True
        if ":typing" not in sections[":requirements"]:
            req = sections[":requirements"]
            assert isinstance(req, list)
            sections[":requirements"] = [*req, ":typing"]
    new_actions: list[SExpr] = []
    for action in actions:
        if isinstance(action, list) and _head(action) == ":action":
            keys = [k for k in action[2:] if isinstance(k, str) and k.startswith(":")]
            if ":parameters" not in keys:
                action = [action[0], action[1], ":parameters", [], *action[2:]]
                changed = True
            action = _order_action_keys(action)
        new_actions.append(action)
    present = [h for h in (_head(e) for e in body) if h in _DOMAIN_ORDER]
    if present != [h for h in _DOMAIN_ORDER if h in present]:
        changed = True
    if actions and body.index(actions[0]) < max(
        (body.index(e) for e in body if _head(e) in _DOMAIN_ORDER), default=-1
    ):
        changed = True
    if not changed:
        return text, False
    ordered = [sections[h] for h in _DOMAIN_ORDER if h in sections]
    rebuilt: SExpr = ["define", *name, *ordered, *new_actions]
    return to_text(rebuilt) + "\n", True


def _order_action_keys(action: list[SExpr]) -> list[SExpr]:
    order = (":parameters", ":precondition", ":effect", ":observe")
    pairs: dict[str, SExpr] = {}
    rest = action[2:]
    for i in range(0, len(rest) - 1, 2):
        key = rest[i]
        if isinstance(key, str):
            pairs[key] = rest[i + 1]
    if list(pairs) == [k for k in order if k in pairs] and len(rest) == 2 * len(pairs):
        return action
    out: list[SExpr] = [action[0], action[1]]
    for key in order:
        if key in pairs:
            out += [key, pairs[key]]
    return out


def normalise_problem(text: str) -> tuple[str, bool]:
    """Drop ``(:hidden ...)`` forms (K-replanner test worlds) from a problem.

    Several ``define`` forms may share a file (a hidden-world preamble, then the problem); the
    one with ``:init`` is kept.

    Returns:
        The text to read and whether it was rewritten.

    Raises:
        SExprError: if the parentheses do not balance.
    """
    exprs = parse_all(text)
    defines = [e for e in exprs if _head(e) == "define"]
    hidden = _contains(exprs, (":hidden",))
    if len(defines) <= 1 and not hidden:
        return text, False

    def has_init(e: SExpr) -> bool:
        return isinstance(e, list) and any(_head(x) == ":init" for x in e)

    chosen = next((e for e in defines if has_init(e)), defines[-1] if defines else None)
    if not isinstance(chosen, list):
        return text, False
    kept = [x for x in chosen if _head(x) != ":hidden"]
    return to_text(kept) + "\n", True


def make_environment() -> Environment:
    """Return the unified-planning environment, quiet (no credits) and lenient on names.

    The global environment is used: the 1.3 reader builds quantifier variables in it whatever
    environment it is given ("type of variable does not belong to the same environment").
    """
    from planner.lazy.environment import global_environment

    env = global_environment()  # its engine factory is built only if an engine is called
    env.credits_stream = None
    env.error_used_name = False
    return env


def read_problem(
    domain_path: str | Path,
    problem_path: str | Path,
    environment: Environment | None = None,
) -> Problem:
    """Parse a PDDL domain and problem (classical or contingent) into a UP problem.

    Args:
        domain_path: the domain file.
        problem_path: the problem file.
        environment: the UP environment to build in (a fresh quiet one by default).

    Returns:
        A ``Problem`` or ``ContingentProblem``.

    Raises:
        PddlError: naming the file (and line, where known) of the first defect.
    """
    return read_pair(domain_path, problem_path).problem(environment)


def read_problem_text(
    domain_text: str,
    problem_text: str,
    domain_name: str = "<domain>",
    problem_name: str = "<problem>",
    environment: Environment | None = None,
) -> Problem:
    """Parse PDDL text; see :func:`read_problem`.

    The problem is built directly from the S-expressions when
    :mod:`planner.reading.builder` covers the text (the same problem unified-planning's
    reader would build, without pyparsing); otherwise the reader reads it. A defect is
    blamed on the file it is in: the domain is read (and built) alone before the problem
    when the pair fails, and checks the reader words misleadingly run first
    (:mod:`planner.reading.checks`). A problem naming another domain gets a
    :class:`PddlWarning` and is read on; if it then cannot be read, the error
    says which domain the problem names (one message, not two).
    """
    pair = check_pair(domain_text, problem_text, domain_name, problem_name)
    return pair.problem(environment)


def read_pair(domain_path: str | Path, problem_path: str | Path) -> PddlPair:
    """Read and check a domain and problem file; see :func:`check_pair`."""
    domain_text = _read(domain_path)
    problem_text = _read(problem_path)
    return check_pair(domain_text, problem_text, str(domain_path), str(problem_path))


def check_pair(
    domain_text: str,
    problem_text: str,
    domain_name: str = "<domain>",
    problem_name: str = "<problem>",
) -> PddlPair:
    """Check PDDL text as :func:`read_problem_text` does, and normalise its dialect.

    Raises:
        PddlError: for a defect the checks find (:mod:`planner.reading.checks`); what only
            unified-planning's reader finds is raised by :meth:`PddlPair.problem`.
    """
    domain_exprs = _parsed(domain_text, domain_name)
    problem_exprs = _parsed(problem_text, problem_name)
    defect = domain_defect(domain_text, domain_exprs)
    if defect is not None:
        raise PddlError(domain_name, defect)
    defect = problem_defect(problem_text, problem_exprs)
    if defect is not None:
        raise PddlError(problem_name, defect)
    mismatch = domain_mismatch(domain_exprs, problem_exprs)
    domain, domain_changed = normalise_domain(domain_text)
    problem, problem_changed = normalise_problem(problem_text)
    note = " (after dialect normalisation)" if domain_changed or problem_changed else ""
    return PddlPair(domain, problem, domain_name, problem_name, note, mismatch)


@dataclass(frozen=True, slots=True)
class PddlPair:
    """A domain and a problem, checked and normalised, to be read into a problem.

    Attributes:
        domain_text: the domain's text in the reader's dialect.
        problem_text: the problem's text in the reader's dialect.
        domain_name: the domain's file, for messages.
        problem_name: the problem's file, for messages.
        note: what messages add when the texts were rewritten (empty if they were not).
        mismatch: what a problem naming another domain is told (``None`` if it names the
            domain): a :class:`PddlWarning` once the pair is read, else the end of the one
            error that says why it cannot be.
    """

    domain_text: str
    problem_text: str
    domain_name: str
    problem_name: str
    note: str = ""
    mismatch: str | None = None

    def lifted(self) -> LiftedProblem | None:
        """Return the pair as the grounder reads it, without unified-planning.

        ``None`` for what :mod:`planner.reading.lifted_builder` leaves to unified-planning
        (:meth:`problem` reads it, and warns or fails).
        """
        lifted = build_lifted(self.domain_text, self.problem_text)
        if lifted is not None:
            self._warn()
        return lifted

    def problem(
        self, environment: Environment | None = None, *, warn: bool = True
    ) -> Problem:
        """Return the pair as a unified-planning ``Problem`` or ``ContingentProblem``.

        ``warn=False`` for a pair :meth:`lifted` has read (and warned of) already.

        Raises:
            PddlError: naming the file (and line, where known) of the first defect (and,
                for a problem naming another domain, that domain).
        """
        try:
            built = self._build(environment)
        except PddlError as error:
            if self.mismatch is None:
                raise
            # One line says it all: the defect, and the other domain it may come from.
            raise PddlError(error.path, f"{error.message} ({self.mismatch})") from None
        if warn:
            self._warn()
        return built

    def _warn(self) -> None:
        if self.mismatch is not None:
            warnings.warn(
                f"{self.problem_name}: {self.mismatch}", PddlWarning, stacklevel=4
            )

    def _build(self, environment: Environment | None) -> Problem:
        """Build the problem (the builder, else the reader)."""
        from planner.lazy.up_io import pddl_reader
        from planner.reading.builder import build_problem

        env = environment or make_environment()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "Name ... already defined" (medpks)
            built = build_problem(self.domain_text, self.problem_text, env)  # as the reader would
            if built is not None:
                return built
            reader = pddl_reader()(environment=env)
            try:
                return reader.parse_problem_string(self.domain_text, self.problem_text)  # type: ignore[no-any-return]
            except Exception as error:  # the reader raises many kinds, some bare
                failure = error
            try:  # whose fault: the domain alone, or the problem
                reader.parse_problem_string(self.domain_text)
            except Exception as error:
                raise PddlError(
                    self.domain_name, _message(error, self.domain_text) + self.note
                ) from None
        raise PddlError(
            self.problem_name, _message(failure, self.problem_text) + self.note
        ) from None


class PddlWarning(UserWarning):
    """Readable PDDL with a defect worth telling (a problem naming another domain)."""


def _parsed(text: str, name: str) -> list[SExpr]:
    try:
        return parse_all(text)
    except SExprError as error:
        raise PddlError(name, str(error)) from None


def _message(error: Exception, text: str) -> str:
    """Return the reader's whole message on one line, with the line of a bare name."""
    if isinstance(error, KeyError) and error.args and isinstance(error.args[0], str):
        name = error.args[0]
        line = line_of(text, r"(?<![\w-])" + re.escape(name) + r"(?![\w-])")
        return at_line(line, f"undefined name {name!r} (a type, object or predicate)")
    words = " ".join(str(error).split())
    return words or type(error).__name__


def _read(path: str | Path) -> str:
    try:
        return read_text(path)
    except FileTextError as error:
        raise PddlError(error.path, error.message) from None
