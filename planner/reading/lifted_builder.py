"""PDDL into the grounder's :class:`LiftedProblem`, without unified-planning.

:func:`build_lifted` reads the S-expressions of the normalised texts the way
:mod:`planner.reading.builder` does, and makes what the grounder reads of the
unified-planning problem that builder would make: the expressions as unified-planning's
expression manager makes them (``and`` / ``or`` of one part is that part, of none
true / false, ``not not p`` is ``p``), a ``when`` condition simplified as its simplifier
simplifies one, one precondition skipped when true, the effects breadth-first. So
``anchorplan plan`` plans a problem the in-process search answers without importing
unified-planning (a fifth of its whole-process time on a small problem), and the ground
task is the one the unified-planning problem grounds to
(``tests/planner/reading/test_lifted_builder.py``, every shared pair with ``--slow``).

What unified-planning would refuse or read otherwise is not read here: a name of no
declaration, a wrong arity, an argument of a type its parameter does not take, an equality
of types with no common ancestor, a name declared twice, a quantifier in a ``when``
condition, and whatever :mod:`planner.reading.builder` does not read. Then the result is
``None`` and the unified-planning problem is read instead, with its own messages.
"""

from __future__ import annotations

from collections import deque
from typing import Any

from planner.grounding.lifted import (
    FALSE,
    TRUE,
    Expr,
    LiftedAction,
    LiftedEffect,
    LiftedProblem,
    Literal,
)
from planner.reading.shapes import (
    DOMAIN_SECTIONS,
    NAME,
    OBJECT,
    OTHER_HEADS,
    PROBLEM_SECTIONS,
    Outside,
    action_parts,
    declared_types,
    define,
    features,
    goal_of,
    init_items,
    names,
    needs_object,
    observed_items,
)
from planner.sexpr import SExpr, parse_all

_CONNECTIVES = ("and", "or", "not", "imply", "=")


def build_lifted(domain_text: str, problem_text: str) -> LiftedProblem | None:
    """Return the problem of the (normalised) PDDL texts, or ``None`` for unified-planning.

    Args:
        domain_text: the domain, as :func:`planner.reading.pddl.normalise_domain` leaves it.
        problem_text: the problem, as :func:`planner.reading.pddl.normalise_problem` does.
    """
    try:
        (domain,) = parse_all(domain_text)
        (problem,) = parse_all(problem_text)
        return _LiftedBuilder().build(domain, problem)
    except Exception:  # noqa: BLE001 (a defect or an unread feature: unified-planning decides)
        return None


def conjoin(parts: list[Expr]) -> Expr:
    """Return ``And(parts)`` as unified-planning makes it.

    >>> conjoin([]), conjoin([("atom", "p", ())])
    (('const', True), ('atom', 'p', ()))
    """
    if not parts:
        return TRUE
    return parts[0] if len(parts) == 1 else ("and", tuple(parts))


def disjoin(parts: list[Expr]) -> Expr:
    """Return ``Or(parts)`` as unified-planning makes it."""
    if not parts:
        return FALSE
    return parts[0] if len(parts) == 1 else ("or", tuple(parts))


def negate(part: Expr) -> Expr:
    """Return ``Not(part)`` as unified-planning makes it (``not not p`` is ``p``)."""
    return part[1] if part[0] == "not" else ("not", part)


class _LiftedBuilder:
    """One problem, read as :mod:`planner.reading.builder` reads it."""

    def __init__(self) -> None:
        self.fathers: dict[str, str | None] = {}  # type -> its father (None: a root)
        self.fluents: dict[str, tuple[str, ...]] = {}  # fluent -> its parameters' types
        self.objects: dict[str, str] = {}  # object -> its type, in the order added
        self.contingent = False

    def build(self, domain: SExpr, problem: SExpr) -> LiftedProblem:
        """Return the problem of the ``domain`` and ``problem`` S-expressions."""
        d = define(domain, "domain", DOMAIN_SECTIONS)
        p = define(problem, "problem", PROBLEM_SECTIONS)
        self.contingent = features(d)
        self._types(d.get(":types", []), needs_object(domain))  # type: ignore[arg-type]
        for section in d.get(":predicates", []):
            for predicate in section[1:]:
                if not isinstance(predicate, list) or not predicate:
                    raise Outside("bad predicate")
                name = predicate[0]
                if not isinstance(name, str) or not NAME.match(name):
                    raise Outside("bad predicate name")
                if name in self.fluents:
                    raise Outside(f"predicate {name} declared twice")
                self.fluents[name] = tuple(self._params(predicate[1:]).values())
        for section in d.get(":constants", []):
            self._add_objects(section[1:])
        actions = [self._action(section) for section in d.get(":action", [])]
        if len({a.name for a in actions}) != len(actions):
            raise Outside("an action declared twice")
        for section in p.get(":objects", []):
            self._add_objects(section[1:])
        (init,) = p.get(":init", [None])
        if init is None:
            raise Outside("no :init")
        true, hidden, oneof, disjunctions = self._init(init[1:])
        goal = self._exp(None, goal_of(p), {})
        return LiftedProblem(
            name=p["name"],
            objects=tuple(self.objects),
            objects_of={
                t: tuple(o for o, k in self.objects.items() if self._is_subtype(k, t))
                for t in self.fathers
            },
            fluents=tuple(self.fluents),
            actions=tuple(actions),
            init=frozenset(true),
            hidden=frozenset(hidden),
            oneof=tuple(oneof),
            disjunctions=tuple(disjunctions),
            goals=() if goal == TRUE else (goal,),
        )

    # Types and the names declared with them.

    def _types(self, sections: list[list[SExpr]], needed: bool) -> None:
        """Resolve each type's father as :mod:`planner.reading.builder` declares them."""
        declared = declared_types(sections, needed)

        def declare(name: str, father_name: str | None) -> None:
            if name in self.fathers:
                return
            father: str | None
            if father_name is None or father_name in self.fathers:
                father = father_name
            elif father_name in declared:
                if name == father_name:
                    raise Outside(f"type {name} is its own subtype")
                declare(father_name, declared[father_name])
                father = father_name
            elif father_name == OBJECT and not needed:
                father = None
            else:  # a father never declared: a root type of its own
                self.fathers[father_name] = None
                father = father_name
            self.fathers[name] = father

        for name, father_name in declared.items():
            declare(name, father_name)
        if needed and OBJECT not in self.fathers:
            self.fathers[OBJECT] = None

    def _type(self, kind: str | None) -> str:
        name = OBJECT if kind is None else kind
        if name not in self.fathers:
            raise Outside(f"undeclared type {kind}")
        return name

    def _is_subtype(self, kind: str, of: str) -> bool:
        """Return whether ``kind`` is ``of`` or one of its descendants."""
        at: str | None = kind
        while at is not None:
            if at == of:
                return True
            at = self.fathers[at]
        return False

    def _related(self, a: str, b: str) -> bool:
        """Return whether two types have a common ancestor (equality between them types)."""
        ancestors = set()
        at: str | None = a
        while at is not None:
            ancestors.add(at)
            at = self.fathers[at]
        at = b
        while at is not None:
            if at in ancestors:
                return True
            at = self.fathers[at]
        return False

    def _params(self, items: list[SExpr]) -> dict[str, str]:
        params: dict[str, str] = {}
        for group, kind in names(items, True):
            for name in group:
                params[name] = self._type(kind)
        return params

    def _add_objects(self, items: list[SExpr]) -> None:
        for group, kind in names(items, False):
            for name in group:
                if name in self.objects:
                    raise Outside(f"object {name} declared twice")
                self.objects[name] = self._type(kind)

    # Actions.

    def _action(self, section: list[SExpr]) -> LiftedAction:
        name, params_list, pre, effect, observed = action_parts(section)
        params = self._params(params_list)
        observes = (
            None
            if observed is None
            else tuple(self._exp(params, e, {}) for e in observed_items(observed))
        )
        preconditions: tuple[Expr, ...] = ()
        if pre is not None:
            condition = self._exp(params, pre, {})
            if condition != TRUE:
                preconditions = (condition,)
        effects = () if effect is None else tuple(self._effects(params, effect))
        return LiftedAction(
            name, tuple(params.items()), preconditions, effects, observes
        )

    def _effects(self, params: dict[str, str], expr: SExpr) -> list[LiftedEffect]:
        """Return the effects of ``expr`` breadth-first, as the reader walks them."""
        out: list[LiftedEffect] = []
        todo: deque[tuple[SExpr, Expr, dict[str, str]]] = deque([(expr, TRUE, {})])
        while todo:
            exp, cond, forall = todo.popleft()
            if not isinstance(exp, list):
                raise Outside("effect")
            if not exp:
                continue
            op = exp[0]
            if op == "and":
                todo.extend((e, cond, forall) for e in exp[1:])
            elif op == "when":
                if len(exp) != 3:
                    raise Outside("when")
                terms = {("p", k): t for k, t in params.items()}
                terms.update({("v", k): t for k, t in forall.items()})
                terms.update({("o", k): t for k, t in self.objects.items()})
                cond = _simplified(self._exp(params, exp[1], forall), terms, self)
                if cond != FALSE:
                    todo.append((exp[2], cond, forall))
            elif op in ("assign", "increase", "decrease", "scale-up", "scale-down"):
                raise Outside("numeric effect")
            elif op == "forall":
                if forall or len(exp) != 3 or not isinstance(exp[1], list):
                    raise Outside("forall effect")
                variables = {}
                for group, kind in names(exp[1], True):
                    for name in group:
                        variables[name] = self._type(kind)
                todo.append((exp[2], cond, variables))
            else:
                value = op != "not"
                if not value and len(exp) != 2:
                    raise Outside("not")
                atom = self._exp(params, exp if value else exp[1], forall)
                if atom[0] != "atom":
                    raise Outside("an effect on no predicate")
                out.append(
                    LiftedEffect(
                        atom,
                        value,
                        None if cond == TRUE else cond,
                        tuple(forall.items()),
                    )
                )
        return out

    # Expressions.

    def _exp(
        self, params: dict[str, str] | None, expr: SExpr, variables: dict[str, str]
    ) -> Expr:
        """Return the expression of ``expr`` (iterative: any depth), typed as it is read."""
        stack: list[tuple[dict[str, str], SExpr, bool]] = [(variables, expr, False)]
        solved: list[tuple[Expr, str | None]] = []  # (expression, type of a term)
        while stack:
            var, exp, done = stack.pop()
            if done:
                assert isinstance(exp, list)
                quantified = exp[0] in ("exists", "forall")  # its body alone solved
                parts = [solved.pop() for _ in ([0] if quantified else exp[1:])]
                solved.append((self._node(str(exp[0]), parts, var), None))
                continue
            if isinstance(exp, list):
                if not exp:
                    solved.append((TRUE, None))
                    continue
                head = exp[0]
                if not isinstance(head, str) or head in OTHER_HEADS:
                    raise Outside("not a Boolean expression of names")
                if head in _CONNECTIVES or (
                    head not in ("exists", "forall") and head in self.fluents
                ):
                    stack.append((var, exp, True))
                    stack.extend((var, e, False) for e in exp[1:])
                elif head in ("exists", "forall"):
                    if len(exp) != 3 or not isinstance(exp[1], list):
                        raise Outside(head)
                    new: dict[str, str] = {}
                    for group, kind in names(exp[1], True):
                        for name in group:
                            new[name] = self._type(kind)
                    if not new:
                        raise Outside(f"{head} of no variable")
                    stack.append((new, exp, True))
                    stack.append(({**var, **new}, exp[2], False))
                else:
                    raise Outside(f"expression ({head} ...)")
                continue
            solved.append(self._leaf(params, exp, var))
        ((result, kind),) = solved
        if kind is not None:
            raise Outside("a term where a condition is due")
        return result

    def _leaf(
        self, params: dict[str, str] | None, name: str, var: dict[str, str]
    ) -> tuple[Expr, str | None]:
        """Return a name's expression and, for a term, its type."""
        if name.startswith("?") and name[1:] in var:
            return ("v", name[1:]), var[name[1:]]
        if name.startswith("?"):
            if params is None or name[1:] not in params:
                raise Outside(f"unknown parameter {name}")
            return ("p", name[1:]), params[name[1:]]
        if name in self.fluents:
            if self.fluents[name]:
                raise Outside(f"predicate {name} without its arguments")
            return ("atom", name, ()), None
        if name in self.objects:
            return ("o", name), self.objects[name]
        raise Outside(f"unknown name {name}")

    def _node(
        self, head: str, parts: list[tuple[Expr, str | None]], var: dict[str, str]
    ) -> Expr:
        """Return the expression ``(head parts...)`` whose parts are read."""
        if head == "=":
            if len(parts) != 2 or any(kind is None for _, kind in parts):
                raise Outside("an equality of two terms")
            (a, ka), (b, kb) = parts
            if not self._related(ka, kb):  # type: ignore[arg-type]
                raise Outside("an equality of unrelated types")
            return ("=", a, b)
        if head in ("exists", "forall"):
            ((body, kind),) = parts
            if kind is not None:
                raise Outside("a term where a condition is due")
            return (head, tuple(var.items()), body)
        if head in ("and", "or", "not", "imply"):
            if any(kind is not None for _, kind in parts):
                raise Outside("a term where a condition is due")
            exprs = [e for e, _ in parts]
            if head == "and":
                return conjoin(exprs)
            if head == "or":
                return disjoin(exprs)
            if head == "not":
                if len(exprs) != 1:
                    raise Outside("not")
                return negate(exprs[0])
            if len(exprs) != 2:
                raise Outside("imply")
            return ("imply", exprs[0], exprs[1])
        signature = self.fluents[head]
        if len(parts) != len(signature):
            raise Outside(f"predicate {head} with {len(parts)} arguments")
        for (_, kind), wanted in zip(parts, signature, strict=True):
            if kind is None or not self._is_subtype(kind, wanted):
                raise Outside(f"an argument of {head} that its type does not take")
        return ("atom", head, tuple(e for e, _ in parts))

    # The initial state.

    def _init(
        self, items: list[SExpr]
    ) -> tuple[
        set[Any], set[Literal], list[tuple[Literal, ...]], list[tuple[Literal, ...]]
    ]:
        """Return the true atoms, the hidden literals, ``oneof`` and ``or`` constraints."""
        true: set[Any] = set()
        hidden: set[Literal] = set()
        oneof: list[tuple[Literal, ...]] = []
        disjunctions: list[tuple[Literal, ...]] = []
        for item in init_items(items):
            op = item[0]
            if op in ("oneof", "or", "unknown"):
                if not self.contingent:
                    raise Outside("a constraint in a classical problem")
                literals = [_literal(self._exp(None, x, {})) for x in item[1:]]
                if op == "unknown":
                    if len(literals) != 1:
                        raise Outside("unknown takes one argument")
                    atom, positive = literals[
                        0
                    ]  # or(not f, f), as unified-planning has it
                    literals = [(atom, not positive), (atom, positive)]
                hidden.update(literals)
                (oneof if op == "oneof" else disjunctions).append(tuple(literals))
                continue
            exp = self._exp(None, item, {})
            if exp[0] == "not":
                if exp[1][0] != "atom":
                    raise Outside("(not ...) of no predicate")
                continue
            if exp[0] != "atom":
                raise Outside("init item is no predicate")
            true.add(_key(exp))
        return true, hidden, oneof, disjunctions


def _key(atom: Expr) -> tuple[str, tuple[str, ...]]:
    """Return the ground atom of an ``("atom", ...)`` expression of objects."""
    if any(a[0] != "o" for a in atom[2]):
        raise Outside("an atom of the initial state with a variable")
    return atom[1], tuple(a[1] for a in atom[2])


def _literal(exp: Expr) -> Literal:
    positive = exp[0] != "not"
    atom = exp if positive else exp[1]
    if atom[0] != "atom":
        raise Outside("a constraint on no predicate")
    return _key(atom), positive


def _simplified(
    exp: Expr,
    terms: dict[Expr, str] | None = None,
    builder: _LiftedBuilder | None = None,
) -> Expr:
    """Return ``exp`` simplified as unified-planning's simplifier does.

    Bottom up: constants folded; ``and`` / ``or`` flattened one level, repeats dropped,
    ``p`` beside ``not p`` decided; ``imply`` of a constant folded; an equality of two
    objects decided, of a term with itself true, of two terms neither of whose types
    (``terms``, by the ``builder``'s types) is the other's subtype false. A quantifier is
    left to unified-planning (Outside).

    >>> p, q = ("atom", "p", ()), ("atom", "q", ())
    >>> _simplified(("and", (p, ("and", (q, p)))))
    ('and', (('atom', 'p', ()), ('atom', 'q', ())))
    >>> _simplified(("or", (p, ("not", p))))
    ('const', True)
    """
    kind = exp[0]
    if kind in ("atom", "const"):
        return exp
    if kind in ("exists", "forall"):
        raise Outside("a quantifier in a when condition")
    if kind == "not":
        return _negated(_simplified(exp[1], terms, builder))
    if kind == "=":  # of two terms
        left, right = exp[1], exp[2]
        if left[0] == "o" and right[0] == "o":
            return TRUE if left[1] == right[1] else FALSE
        if left == right:
            return TRUE
        if terms is None or builder is None:
            raise Outside("an equality of terms of unknown types")
        a, b = terms[left], terms[right]
        if not builder._is_subtype(a, b) and not builder._is_subtype(b, a):
            return FALSE
        return exp
    if kind == "imply":
        premise = _simplified(exp[1], terms, builder)
        conclusion = _simplified(exp[2], terms, builder)
        if premise[0] == "const":
            return conclusion if premise[1] else TRUE
        if conclusion[0] == "const":
            return TRUE if conclusion[1] else negate(premise)
        return TRUE if premise == conclusion else ("imply", premise, conclusion)
    parts = [_simplified(e, terms, builder) for e in exp[1]]
    if len(parts) == 2 and parts[0] == parts[1]:
        return parts[0]
    absorbing, neutral = (FALSE, TRUE) if kind == "and" else (TRUE, FALSE)
    kept: dict[Expr, bool] = {}
    for part in parts:
        if part == neutral:
            continue
        if part == absorbing:
            return absorbing
        for sub in part[1] if part[0] == kind else (part,):
            if _negated(sub) in kept:
                return absorbing
            kept[sub] = True
    if not kept:
        return neutral
    if len(kept) == 1:
        return next(iter(kept))
    return (kind, tuple(kept))


def _negated(exp: Expr) -> Expr:
    """Return the simplifier's negation of ``exp``: a constant flipped, ``not`` dropped."""
    if exp[0] == "const":
        return FALSE if exp[1] else TRUE
    return negate(exp)
