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
        d = define(domain, "domain", DOMAIN_SECTIONS)
        p = define(problem, "problem", PROBLEM_SECTIONS)
        cls = ContingentProblem if features(d) else Problem
        out = cls(
            d["name"], self.env, initial_defaults={self.tm.BoolType(): self.em.FALSE()}
        )
        self._declare_types(d.get(":types", []), needs_object(domain), out)  # type: ignore[arg-type]
        for section in d.get(":predicates", []):
            for predicate in section[1:]:
                if not isinstance(predicate, list) or not predicate:
                    raise Outside("bad predicate")
                name = predicate[0]
                if not isinstance(name, str) or not NAME.match(name):
                    raise Outside("bad predicate name")
                out.add_fluent(
                    Fluent(name, self.tm.BoolType(), self._params(predicate[1:]), self.env)
                )
        for section in d.get(":constants", []):
            for group, kind in names(section[1:], False):
                for name in group:
                    self._add_object(out, Object(name, self._type(kind), self.env))
        for section in d.get(":action", []):
            out.add_action(self._action(out, section))
        out.name = p["name"]
        for section in p.get(":objects", []):
            for group, kind in names(section[1:], False):
                for name in group:
                    self._add_object(
                        out, Object(name, self._type(kind), out.environment)
                    )
        (init,) = p.get(":init", [None])
        if init is None:
            raise Outside("no :init")
        self._init(out, init[1:])
        out.add_goal(self._exp(out, None, goal_of(p), {}))
        return out

    def _add_object(self, problem: Problem, obj: Object) -> None:
        problem.add_object(obj)
        self.objects.setdefault(obj.name, obj)

    def _declare_types(
        self, sections: list[list[SExpr]], needed: bool, problem: Problem
    ) -> None:
        """Declare the types as the reader does (``object`` as the root when needed)."""
        declared = declared_types(sections, needed)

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
                    raise Outside(f"type {name} is its own subtype")
                declare(father_name, declared[father_name])
                father = self.types[father_name]
            elif father_name == OBJECT and not needed:
                father = None
            else:
                father = self.tm.UserType(father_name, None)
                self.types[father_name] = father
            self.types[name] = self.tm.UserType(name, father)
            problem._add_user_type(self.types[name])

        for name, father_name in declared.items():
            declare(name, father_name)
        if needed and OBJECT not in self.types:
            self.types[OBJECT] = self.tm.UserType(OBJECT, None)

    def _type(self, kind: str | None) -> Any:
        type_ = self.types.get(OBJECT if kind is None else kind)
        if type_ is None:
            raise Outside(f"undeclared type {kind}")
        return type_

    def _params(self, items: list[SExpr]) -> OrderedDict[str, Any]:
        params: OrderedDict[str, Any] = OrderedDict()
        for group, kind in names(items, True):
            for name in group:
                params[name] = self._type(kind)
        return params

    def _action(self, problem: Problem, section: list[SExpr]) -> InstantaneousAction:
        """Return the action of an ``(:action name :parameters (...) ...)`` section."""
        name, params_list, pre, effect, observed = action_parts(section)
        params = self._params(params_list)
        act: InstantaneousAction
        if observed is not None:
            sensing = SensingAction(name, params, self.env)
            for item in observed_items(observed):
                sensing.add_observed_fluent(self._exp(problem, sensing, item, {}))
            act = sensing
        else:
            act = InstantaneousAction(name, params, self.env)
        if pre is not None:
            act.add_precondition(self._exp(problem, act, pre, {}))
        if effect is not None:
            self._effects(problem, act, effect)
        return act

    def _effects(self, problem: Problem, act: InstantaneousAction, expr: SExpr) -> None:
        """Add the effects of ``expr`` breadth-first, as the reader walks them."""
        todo: deque[tuple[SExpr, Any, dict[str, Variable]]] = deque([(expr, True, {})])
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
                cond = self._exp(problem, act, exp[1], forall).simplify()
                if not cond.is_false():
                    todo.append((exp[2], cond, forall))
            elif op == "not":
                if len(exp) != 2:
                    raise Outside("not")
                fluent = self._exp(problem, act, exp[1], forall)
                act.add_effect(fluent, self.em.FALSE(), cond, forall=tuple(forall.values()))
            elif op == "forall":
                if forall or len(exp) != 3 or not isinstance(exp[1], list):
                    raise Outside("forall effect")
                variables: dict[str, Variable] = {}
                for group, kind in names(exp[1], True):
                    for name in group:
                        variables[name] = Variable(name, self._type(kind))
                todo.append((exp[2], cond, variables))
            elif op in ("assign", "increase", "decrease", "scale-up", "scale-down"):
                raise Outside("numeric effect")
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
                if not isinstance(head, str) or head in OTHER_HEADS:
                    raise Outside("not a Boolean expression of names")
                if head in self.ops or (
                    head not in ("exists", "forall") and problem.has_fluent(head)
                ):
                    stack.append((var, exp, True))
                    stack.extend((var, e, False) for e in exp[1:])
                elif head in ("exists", "forall"):
                    if len(exp) != 3 or not isinstance(exp[1], list):
                        raise Outside(head)
                    new: dict[str, Variable] = {}
                    for group, kind in names(exp[1], True):
                        for name in group:
                            new[name] = Variable(name, self._type(kind), self.env)
                    stack.append((new, exp, True))
                    stack.append(({**var, **new}, exp[2], False))
                else:
                    raise Outside(f"expression ({head} ...)")
                continue
            if exp.startswith("?") and exp[1:] in var:
                solved.append(self.em.VariableExp(var[exp[1:]]))
            elif exp.startswith("?"):
                if act is None:
                    raise Outside("a variable outside an action")
                solved.append(self.em.ParameterExp(act.parameter(exp[1:])))
            elif problem.has_fluent(exp):
                solved.append(self.em.FluentExp(problem.fluent(exp)))
            elif exp in self.objects:
                solved.append(self.em.ObjectExp(self.objects[exp]))
            else:
                raise Outside(f"unknown name {exp}")
        (result,) = solved
        return result

    def _init(self, problem: Problem, items: list[SExpr]) -> None:
        """Set the initial state: atoms, and ``oneof`` / ``or`` / ``unknown`` constraints."""
        for item in init_items(items):
            op = item[0]
            if op in ("oneof", "or", "unknown"):
                if not isinstance(problem, ContingentProblem):
                    raise Outside("a constraint in a classical problem")
                args = [self._exp(problem, None, x, {}) for x in item[1:]]
                if op == "oneof":
                    problem.add_oneof_initial_constraint(args)
                elif op == "or":
                    problem.add_or_initial_constraint(args)
                elif len(args) != 1:
                    raise Outside("unknown takes one argument")
                else:
                    problem.add_unknown_initial_constraint(args[0])
                continue
            exp = self._exp(problem, None, item, {})
            if exp.is_not():
                if not exp.arg(0).is_fluent_exp():
                    raise Outside("(not ...) of no predicate")
                continue
            if not exp.is_fluent_exp():
                raise Outside("init item is no predicate")
            problem.set_initial_value(exp, self.em.TRUE())
