"""PDDL into unified-planning's model without its parser: the same problem, built directly.

unified-planning's PDDL reader needs pyparsing and its grammar (a third of what reading a
small problem costs in a fresh process) and parses slowly. :func:`build_problem` reads the
S-expressions (:mod:`planner.sexpr`) of the text :mod:`planner.reading.pddl` normalised, and
builds the ``Problem`` / ``ContingentProblem`` with the model calls the 1.3 reader makes, in
its order: types (``object`` as it does), predicates, constants, actions (parameters, the
precondition as one expression, effects breadth-first with ``when`` and ``forall`` as it
walks them, observed fluents), objects, the initial state (``oneof``, ``or``, ``unknown``),
the goal. It covers what the contingent benchmarks and the planner's own problems use:
Boolean predicates, ``and`` ``or`` ``not`` ``imply`` ``=`` ``exists`` ``forall``, conditional
and ``forall`` effects, ``:observe``. Anything else — numeric functions, durative actions,
hierarchies, metrics, a name the reader's grammar refuses, any defect — returns ``None``, and
the reader itself reads the text: what it accepts, and every error message, stay its own.
"""

from __future__ import annotations

import re
from collections import OrderedDict, deque
from typing import Any

from unified_planning.environment import Environment
from unified_planning.model import (
    ContingentProblem,
    Fluent,
    InstantaneousAction,
    Object,
    Problem,
    Variable,
)
from unified_planning.model.action import SensingAction

from planner.sexpr import SExpr, parse_all

_NAME = re.compile(r"[a-z][a-z0-9_-]*\Z")
_OBJECT = "object"
_DOMAIN_SECTIONS = (":requirements", ":types", ":constants", ":predicates")
_PROBLEM_SECTIONS = (":requirements", ":objects", ":init", ":goal")
_ACTION_KEYS = (":parameters", ":precondition", ":effect", ":observe")
#: The reader's requirement keywords (its grammar refuses any other).
_REQUIREMENTS = frozenset(
    ":strips :typing :negative-preconditions :disjunctive-preconditions :equality"
    " :existential-preconditions :universal-preconditions :quantified-preconditions"
    " :conditional-effects :fluents :numeric-fluents :adl :durative-actions"
    " :duration-inequalities :timed-initial-literals :timed-initial-effects"
    " :action-costs :hierarchy :method-preconditions :constraints :contingent"
    " :preferences :time :continuous-effects".split()
)
#: Heads the reader reads as numeric or trajectory expressions (before any predicate).
_OTHER_HEADS = frozenset(
    "- + * / >= <= > < always sometime sometime-before sometime-after at-most-once".split()
)


class _Outside(Exception):
    """Text outside what the builder reads: the reader reads it."""


def build_problem(domain_text: str, problem_text: str, env: Environment) -> Problem | None:
    """Return the problem of the (normalised) PDDL texts, or ``None`` for the reader to read.

    Args:
        domain_text: the domain, as :func:`planner.reading.pddl.normalise_domain` leaves it.
        problem_text: the problem, as :func:`planner.reading.pddl.normalise_problem` does.
        env: the unified-planning environment to build in.
    """
    try:
        (domain,) = parse_all(domain_text)
        (problem,) = parse_all(problem_text)
        return _Builder(env).build(domain, problem)
    except Exception:  # noqa: BLE001 (a defect or an unread feature: the reader decides)
        return None


def _names(items: list[SExpr], variables: bool) -> list[tuple[list[str], str | None]]:
    """Split a typed list (``?a ?b - t ?c``) into groups of names and their type, if any."""
    groups: list[tuple[list[str], str | None]] = []
    names: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if item == "-":
            if not names or i + 1 >= len(items):
                raise _Outside("a type without names")
            kind = items[i + 1]
            if not isinstance(kind, str) or not _NAME.match(kind):
                raise _Outside(f"bad type {kind!r}")
            groups.append((names, kind))
            names = []
            i += 2
            continue
        if not isinstance(item, str):
            raise _Outside(f"not a name: {item!r}")
        if variables:
            if not item.startswith("?"):
                raise _Outside(f"not a variable: {item}")
            item = item[1:]
        if not _NAME.match(item):
            raise _Outside(f"bad name {item!r}")
        names.append(item)
        i += 1
    if names:
        groups.append((names, None))
    return groups


def _needs_object(domain: list[SExpr]) -> bool:
    """Return whether a name is untyped or typed ``object`` (the reader's own test)."""
    for section in domain[2:]:
        assert isinstance(section, list)
        head = section[0]
        if head == ":predicates":
            groups = [
                g for p in section[1:] if isinstance(p, list) for g in _names(p[1:], True)
            ]
        elif head == ":constants":
            groups = _names(section[1:], False)
        elif head == ":action":
            groups = _names(_key(section, ":parameters") or [], True)
        else:
            continue
        if any(kind is None or kind == _OBJECT for _, kind in groups):
            return True
    return False


def _key(action: list[SExpr], key: str) -> Any:
    """Return the value after ``key`` in an action's key-value list, or None."""
    for i in range(2, len(action) - 1, 2):
        if action[i] == key:
            return action[i + 1]
    return None


class _Builder:
    """One problem built in ``env``, as the 1.3 reader builds it."""

    def __init__(self, env: Environment) -> None:
        self.env = env
        self.em = env.expression_manager
        self.tm = env.type_manager
        self.types: dict[str, Any] = {}
        # The problem's objects by name, as they are added (the problem's own lookup
        # scans its list: quadratic in the objects over a whole problem).
        self.objects: dict[str, Object] = {}
        self.ops = {
            "and": self.em.And,
            "or": self.em.Or,
            "not": self.em.Not,
            "imply": self.em.Implies,
            "=": self.em.Equals,
        }

    def build(self, domain: SExpr, problem: SExpr) -> Problem:
        """Return the problem of the ``domain`` and ``problem`` S-expressions."""
        d = self._define(domain, "domain", _DOMAIN_SECTIONS)
        p = self._define(problem, "problem", _PROBLEM_SECTIONS)
        features = set(d.get(":requirements", [[None]])[0][1:])
        if not features <= _REQUIREMENTS or ":requirements" in d and not features:
            raise _Outside("requirements")
        cls = ContingentProblem if ":contingent" in features else Problem
        if ":hierarchy" in features:
            raise _Outside("hierarchical")
        out = cls(
            d["name"], self.env, initial_defaults={self.tm.BoolType(): self.em.FALSE()}
        )
        self._declare_types(d.get(":types", []), _needs_object(domain), out)  # type: ignore[arg-type]
        for section in d.get(":predicates", []):
            for predicate in section[1:]:
                if not isinstance(predicate, list) or not predicate:
                    raise _Outside("bad predicate")
                name = predicate[0]
                if not isinstance(name, str) or not _NAME.match(name):
                    raise _Outside("bad predicate name")
                out.add_fluent(
                    Fluent(name, self.tm.BoolType(), self._params(predicate[1:]), self.env)
                )
        for section in d.get(":constants", []):
            for names, kind in _names(section[1:], False):
                for name in names:
                    self._add_object(out, Object(name, self._type(kind), self.env))
        for section in d.get(":action", []):
            out.add_action(self._action(out, section))
        out.name = p["name"]
        for section in p.get(":objects", []):
            for names, kind in _names(section[1:], False):
                for name in names:
                    self._add_object(
                        out, Object(name, self._type(kind), out.environment)
                    )
        (init,) = p.get(":init", [None])
        if init is None:
            raise _Outside("no :init")
        self._init(out, init[1:])
        goals = p.get(":goal")
        if goals is None or len(goals[0]) != 2:
            raise _Outside("no goal, or not one")
        out.add_goal(self._exp(out, None, goals[0][1], {}))
        return out

    def _add_object(self, problem: Problem, obj: Object) -> None:
        problem.add_object(obj)
        self.objects.setdefault(obj.name, obj)

    def _define(
        self, expr: SExpr, kind: str, allowed: tuple[str, ...]
    ) -> dict[str, Any]:
        """Return the sections of a ``(define (kind name) ...)``, in the reader's order."""
        if not isinstance(expr, list) or len(expr) < 2 or expr[0] != "define":
            raise _Outside("not a define")
        head = expr[1]
        if not isinstance(head, list) or len(head) != 2 or head[0] != kind:
            raise _Outside(f"no ({kind} name)")
        if not isinstance(head[1], str) or not _NAME.match(head[1]):
            raise _Outside("bad name")
        sections: dict[str, Any] = {"name": head[1]}
        rest = expr[2:]
        if kind == "problem":
            if (
                not rest
                or not isinstance(rest[0], list)
                or len(rest[0]) != 2
                or rest[0][0] != ":domain"
                or not isinstance(rest[0][1], str)
                or not _NAME.match(rest[0][1])
            ):
                raise _Outside("no (:domain name)")
            rest = rest[1:]
        order = [*allowed, ":action"] if kind == "domain" else list(allowed)
        last = -1
        for section in rest:
            if not isinstance(section, list) or not section:
                raise _Outside("bad section")
            head_word = section[0]
            if head_word not in order:
                raise _Outside(f"section {head_word!r}")
            rank = order.index(head_word)
            if rank < last or (rank == last and head_word != ":action"):
                raise _Outside("sections out of order")
            last = rank
            if len(section) == 1 and head_word in (":types", ":predicates", ":goal"):
                raise _Outside(f"empty {head_word}")  # the reader wants one at least
            sections.setdefault(head_word, []).append(section)
        return sections

    def _declare_types(
        self, sections: list[list[SExpr]], needed: bool, problem: Problem
    ) -> None:
        """Declare the types as the reader does (``object`` as the root when needed)."""
        declared: dict[str, str | None] = {}
        for section in sections:
            for names, father in _names(section[1:], False):
                if father is None and needed:
                    father = _OBJECT
                for name in names:
                    if name in declared:
                        raise _Outside(f"type {name} declared twice")
                    if name == _OBJECT:
                        father = None
                    declared[name] = father

        def declare(name: str, father_name: str | None) -> None:
            if name in self.types:
                return
            father: Any
            if father_name is None:
                father = None
            elif father_name in self.types:
                father = self.types[father_name]
            elif father_name in declared:
                if name == father_name:
                    raise _Outside(f"type {name} is its own subtype")
                declare(father_name, declared[father_name])
                father = self.types[father_name]
            elif father_name == _OBJECT and not needed:
                father = None
            else:
                father = self.tm.UserType(father_name, None)
                self.types[father_name] = father
            self.types[name] = self.tm.UserType(name, father)
            problem._add_user_type(self.types[name])

        for name, father_name in declared.items():
            declare(name, father_name)
        if needed and _OBJECT not in self.types:
            self.types[_OBJECT] = self.tm.UserType(_OBJECT, None)

    def _type(self, kind: str | None) -> Any:
        type_ = self.types.get(_OBJECT if kind is None else kind)
        if type_ is None:
            raise _Outside(f"undeclared type {kind}")
        return type_

    def _params(self, items: list[SExpr]) -> OrderedDict[str, Any]:
        params: OrderedDict[str, Any] = OrderedDict()
        for names, kind in _names(items, True):
            for name in names:
                params[name] = self._type(kind)
        return params

    def _action(self, problem: Problem, section: list[SExpr]) -> InstantaneousAction:
        """Return the action of an ``(:action name :parameters (...) ...)`` section."""
        if len(section) < 4 or len(section) % 2:
            raise _Outside("bad action")
        name = section[1]
        if not isinstance(name, str) or not _NAME.match(name):
            raise _Outside("bad action name")
        keys = section[2::2]
        if keys[0] != ":parameters" or any(k not in _ACTION_KEYS for k in keys):
            raise _Outside("action keys")
        if [k for k in _ACTION_KEYS if k in keys] != keys or len(set(keys)) != len(keys):
            raise _Outside("action keys out of order")
        params_list = _key(section, ":parameters")
        if not isinstance(params_list, list):
            raise _Outside("parameters")
        params = self._params(params_list)
        observed = _key(section, ":observe")
        act: InstantaneousAction
        if observed is not None:
            sensing = SensingAction(name, params, self.env)
            if not isinstance(observed, list) or not observed:
                raise _Outside("observe")
            items = observed[1:] if observed[:1] == ["and"] else [observed]
            for item in items:
                sensing.add_observed_fluent(self._exp(problem, sensing, item, {}))
            act = sensing
        else:
            act = InstantaneousAction(name, params, self.env)
        pre = _key(section, ":precondition")
        if pre is not None:
            if not isinstance(pre, list):
                raise _Outside("precondition")
            act.add_precondition(self._exp(problem, act, pre, {}))
        effect = _key(section, ":effect")
        if effect is not None:
            if not isinstance(effect, list):
                raise _Outside("effect")
            self._effects(problem, act, effect)
        return act

    def _effects(self, problem: Problem, act: InstantaneousAction, expr: SExpr) -> None:
        """Add the effects of ``expr`` breadth-first, as the reader walks them."""
        todo: deque[tuple[SExpr, Any, dict[str, Variable]]] = deque([(expr, True, {})])
        while todo:
            exp, cond, forall = todo.popleft()
            if not isinstance(exp, list):
                raise _Outside("effect")
            if not exp:
                continue
            op = exp[0]
            if op == "and":
                todo.extend((e, cond, forall) for e in exp[1:])
            elif op == "when":
                if len(exp) != 3:
                    raise _Outside("when")
                cond = self._exp(problem, act, exp[1], forall).simplify()
                if not cond.is_false():
                    todo.append((exp[2], cond, forall))
            elif op == "not":
                if len(exp) != 2:
                    raise _Outside("not")
                fluent = self._exp(problem, act, exp[1], forall)
                act.add_effect(fluent, self.em.FALSE(), cond, forall=tuple(forall.values()))
            elif op == "forall":
                if forall or len(exp) != 3 or not isinstance(exp[1], list):
                    raise _Outside("forall effect")
                variables: dict[str, Variable] = {}
                for names, kind in _names(exp[1], True):
                    for name in names:
                        variables[name] = Variable(name, self._type(kind))
                todo.append((exp[2], cond, variables))
            elif op in ("assign", "increase", "decrease", "scale-up", "scale-down"):
                raise _Outside("numeric effect")
            else:
                fluent = self._exp(problem, act, exp, forall)
                act.add_effect(fluent, self.em.TRUE(), cond, forall=tuple(forall.values()))

    def _exp(
        self, problem: Problem, act: Any, expr: SExpr, variables: dict[str, Variable]
    ) -> Any:
        """Return the expression of ``expr`` (iterative: any depth), as the reader builds it."""
        stack: list[tuple[dict[str, Variable], SExpr, bool]] = [(variables, expr, False)]
        solved: list[Any] = []
        while stack:
            var, exp, done = stack.pop()
            if done:
                assert isinstance(exp, list)
                head = exp[0]
                if head in self.ops:
                    solved.append(self.ops[head](*[solved.pop() for _ in exp[1:]]))
                elif head in ("exists", "forall"):
                    quantifier = self.em.Exists if head == "exists" else self.em.Forall
                    solved.append(quantifier(solved.pop(), *var.values()))
                else:
                    fluent = problem.fluent(head)
                    solved.append(
                        self.em.FluentExp(fluent, tuple(solved.pop() for _ in exp[1:]))
                    )
                continue
            if isinstance(exp, list):
                if not exp:
                    solved.append(self.em.TRUE())
                    continue
                head = exp[0]
                if not isinstance(head, str) or head in _OTHER_HEADS:
                    raise _Outside("not a Boolean expression of names")
                if head in self.ops or (
                    head not in ("exists", "forall") and problem.has_fluent(head)
                ):
                    stack.append((var, exp, True))
                    stack.extend((var, e, False) for e in exp[1:])
                elif head in ("exists", "forall"):
                    if len(exp) != 3 or not isinstance(exp[1], list):
                        raise _Outside(head)
                    new: dict[str, Variable] = {}
                    for names, kind in _names(exp[1], True):
                        for name in names:
                            new[name] = Variable(name, self._type(kind), self.env)
                    stack.append((new, exp, True))
                    stack.append(({**var, **new}, exp[2], False))
                else:
                    raise _Outside(f"expression ({head} ...)")
                continue
            if exp.startswith("?") and exp[1:] in var:
                solved.append(self.em.VariableExp(var[exp[1:]]))
            elif exp.startswith("?"):
                if act is None:
                    raise _Outside("a variable outside an action")
                solved.append(self.em.ParameterExp(act.parameter(exp[1:])))
            elif problem.has_fluent(exp):
                solved.append(self.em.FluentExp(problem.fluent(exp)))
            elif exp in self.objects:
                solved.append(self.em.ObjectExp(self.objects[exp]))
            else:
                raise _Outside(f"unknown name {exp}")
        (result,) = solved
        return result

    def _init(self, problem: Problem, items: list[SExpr]) -> None:
        """Set the initial state: atoms, and ``oneof`` / ``or`` / ``unknown`` constraints."""
        if len(items) == 1 and isinstance(items[0], list) and items[0][:1] == ["and"]:
            items = items[0][1:]
        for item in items:
            if not isinstance(item, list) or not item or not isinstance(item[0], str):
                raise _Outside("init item")
            op = item[0]
            when = item[1] if op == "at" and len(item) == 3 else None
            if op == "=" or isinstance(when, str) and when.replace(".", "", 1).isdigit():
                raise _Outside("numeric or timed init")
            if op in ("oneof", "or", "unknown"):
                if not isinstance(problem, ContingentProblem):
                    raise _Outside("a constraint in a classical problem")
                args = [self._exp(problem, None, x, {}) for x in item[1:]]
                if op == "oneof":
                    problem.add_oneof_initial_constraint(args)
                elif op == "or":
                    problem.add_or_initial_constraint(args)
                elif len(args) != 1:
                    raise _Outside("unknown takes one argument")
                else:
                    problem.add_unknown_initial_constraint(args[0])
                continue
            exp = self._exp(problem, None, item, {})
            if exp.is_not():
                if not exp.arg(0).is_fluent_exp():
                    raise _Outside("(not ...) of no predicate")
                continue
            if not exp.is_fluent_exp():
                raise _Outside("init item is no predicate")
            problem.set_initial_value(exp, self.em.TRUE())
