"""Rewrite object-valued fluents and true defaults into the Boolean vocabulary of the grounder.

unified-planning's documentation models a robot's place as an object-valued fluent
(``robot_at: Location``, ``Equals(robot_at, l)``) and lets fluents default to any value. The
planner's grounder and product problems work on Boolean atoms, so a problem that uses these
is rewritten first, into an equivalent problem of the same class:

* a fluent ``f(x̄): T`` of a user type ``T`` becomes the Boolean fluent ``f(x̄, value: T)``,
  true exactly for the fluent's value; ``Equals(f(x̄), o)`` becomes ``f(x̄, o)``, and any
  other use of ``f(x̄)`` as a term is expanded over ``T``'s objects (``Equals(f, g)`` is
  ``∨_v f(v) ∧ g(v)``);
* ``f(x̄) := e`` sets ``f(x̄, e)`` and clears ``f(x̄, u)`` for every other object ``u``;
* a sensing action that observes ``f(x̄)`` observes every ``f(x̄, v)`` (one outcome is true);
* hidden facts ``Equals(f(x̄), o)`` (as in ``oneof`` constraints) become hidden atoms
  ``f(x̄, o)``, and a ``oneof`` over the hidden values of each hidden ``f(x̄)`` keeps the
  fluent single-valued in every initial world;
* a fluent whose default is true (or an object) gets its default as explicit initial values;
* a Boolean fluent assigned an expression, ``p := e`` (``here := Equals(robot_at, r2)``),
  becomes two conditional effects, ``when e: p := true`` and ``when ¬e: p := false``
  (``e`` read in the state before the action, as every effect condition is).

An object fluent has a value in every state: one that has neither an initial value, nor a
default, nor values named as hidden is refused (the Boolean atoms would all be false, a state
of no world of the problem).

unified-planning's own ``USER_TYPE_FLUENTS_REMOVING`` compiler accepts only classical
(``ACTION_BASED``) problems, so it cannot rewrite a ``ContingentProblem`` with its hidden facts.
Numeric fluents, durative actions and the rest stay outside the planner's vocabulary: the
grounder names them in a :class:`~planner.grounding.ground.GroundingError`.
"""

from __future__ import annotations

import itertools
from collections import OrderedDict
from collections.abc import Iterable

from unified_planning.model import (
    ContingentProblem,
    Fluent,
    FNode,
    InstantaneousAction,
    Problem,
    SensingAction,
)
from unified_planning.model.effect import Effect

#: The name of the value parameter added to a rewritten object-valued fluent.
VALUE_PARAMETER = "value__"


class VocabularyError(ValueError):
    """A problem feature the rewriting into Boolean fluents does not cover."""


def needs_rewrite(problem: Problem) -> bool:
    """Return whether ``problem`` has what the grounder does not read as it is.

    Object-valued fluents, true defaults, or a Boolean fluent assigned an expression.
    """
    for fluent in problem.fluents:
        if fluent.type.is_user_type():
            return True
        default = problem.fluents_defaults.get(fluent)
        if (
            fluent.type.is_bool_type()
            and default is not None
            and default.is_bool_constant()
            and default.bool_constant_value()
        ):
            return True
    return any(
        isinstance(action, InstantaneousAction)
        and any(
            eff.fluent.type.is_bool_type() and not eff.value.is_bool_constant()
            for eff in action.effects
        )
        for action in problem.actions
    )


def to_boolean(problem: Problem) -> Problem:
    """Return ``problem`` with only Boolean fluents, all defaulting to false.

    A problem that already is so is returned as it is (the same object).

    Raises:
        VocabularyError: for an object-valued fluent nested inside an observed fluent, an
            object fluent whose value is hidden without naming values, or one that has no
            initial value at all.
    """
    if not needs_rewrite(problem):
        return problem
    return _Rewriter(problem).problem


class _Rewriter:
    def __init__(self, source: Problem) -> None:
        self.source = source
        env = source.environment
        self.em = env.expression_manager
        contingent = isinstance(source, ContingentProblem)
        out = (ContingentProblem if contingent else Problem)(source.name, env)
        out.add_objects(source.all_objects)
        for t in source.user_types:
            if not out.has_type(t.name):
                out._add_user_type(t)
        self.fluents: dict[str, Fluent] = {}  # source name -> target fluent
        self.valued: set[str] = set()  # names of object-valued source fluents
        for fluent in source.fluents:
            if fluent.type.is_user_type():
                signature = [*fluent.signature]
                params = OrderedDict((p.name, p.type) for p in signature)
                params[VALUE_PARAMETER] = fluent.type
                new = Fluent(fluent.name, env.type_manager.BoolType(), params, env)
                self.valued.add(fluent.name)
            else:
                new = fluent
            self.fluents[fluent.name] = new
            out.add_fluent(new, default_initial_value=False)
        self.out = out
        for action in source.actions:
            out.add_action(self._action(action))
        for goal in source.goals:
            out.add_goal(self.expr(goal))
        hidden_values = self._hidden(source) if contingent else {}
        self._initial(hidden_values)
        if contingent:
            self._constraints(hidden_values)

    @property
    def problem(self) -> Problem:
        return self.out

    def values(self, type_) -> list[FNode]:  # type: ignore[no-untyped-def]
        return [self.em.ObjectExp(o) for o in self.source.objects(type_)]

    def atom(self, term: FNode, value: FNode) -> FNode:
        """Return the Boolean atom ``f(x̄, value)`` of the object-fluent term ``f(x̄)``."""
        args = [self.expr(a) for a in term.args]
        if any(self._object_terms(a) for a in args):
            raise VocabularyError(f"object fluent nested inside {term}")
        return self.em.FluentExp(self.fluents[term.fluent().name], [*args, value])

    def _is_valued(self, node: FNode) -> bool:
        return node.is_fluent_exp() and node.fluent().name in self.valued

    def _is_term(self, node: FNode) -> bool:
        """Return whether ``node`` is an object fluent of objects, parameters or variables."""
        return self._is_valued(node) and not any(
            self._object_terms(a) for a in node.args
        )

    def _object_terms(self, node: FNode) -> list[FNode]:
        """Return the object-fluent terms of ``node``, innermost first."""
        found: list[FNode] = []
        for arg in node.args:
            found.extend(self._object_terms(arg))
        if self._is_valued(node):
            found.append(node)
        return found

    def expr(self, node: FNode) -> FNode:
        """Rewrite a Boolean expression of the source problem."""
        em = self.em
        if node.is_exists() or node.is_forall():
            make = em.Exists if node.is_exists() else em.Forall
            return make(self.expr(node.arg(0)), *node.variables())
        if node.is_and():
            return em.And([self.expr(a) for a in node.args])
        if node.is_or():
            return em.Or([self.expr(a) for a in node.args])
        if node.is_not():
            return em.Not(self.expr(node.arg(0)))
        if node.is_implies():
            return em.Implies(self.expr(node.arg(0)), self.expr(node.arg(1)))
        if node.is_iff():
            return em.Iff(self.expr(node.arg(0)), self.expr(node.arg(1)))
        if node.is_equals():
            left, right = node.args
            if self._is_term(left) and not self._object_terms(right):
                return self.atom(left, right)
            if self._is_term(right) and not self._object_terms(left):
                return self.atom(right, left)
        terms = [t for a in node.args for t in self._object_terms(a)]
        if not terms:
            return node
        # p(..., f(x̄), ...) is the disjunction over f's values v of f(x̄, v) ∧ p(..., v, ...).
        term = terms[0]
        return em.Or(
            em.And(self.atom(term, value), self.expr(node.substitute({term: value})))
            for value in self.values(term.fluent().type)
        )

    def _action(self, action) -> InstantaneousAction:  # type: ignore[no-untyped-def]
        if not isinstance(action, InstantaneousAction):
            return action  # the grounder names what is not instantaneous
        params = OrderedDict((p.name, p.type) for p in action.parameters)
        env = self.source.environment
        new: InstantaneousAction
        if isinstance(action, SensingAction):
            new = SensingAction(action.name, params, env)
            for node in self.em.auto_promote(action.observed_fluents):
                if self._is_valued(node):
                    if not self._is_term(node):
                        raise VocabularyError(
                            f"sensing action {action.name} observes {node}, an object "
                            "fluent of an object fluent: observe a fluent of objects or "
                            "parameters"
                        )
                    for value in self.values(node.fluent().type):
                        new.add_observed_fluent(self.atom(node, value))
                else:
                    new.add_observed_fluent(self.expr(node))
        else:
            new = InstantaneousAction(action.name, params, env)
        for pre in action.preconditions:
            new.add_precondition(self.expr(pre))
        pinned = self._pinned(action.preconditions)
        for eff in action.effects:
            for effect in self._effects(eff, pinned):
                new._add_effect_instance(effect)
        return new

    def _pinned(self, preconditions: list[FNode]) -> dict[FNode, FNode]:
        """Return the object-fluent terms whose value a precondition fixes: ``f(x̄) = p``."""
        pinned: dict[FNode, FNode] = {}
        conjuncts: list[FNode] = []
        for pre in preconditions:
            conjuncts.extend(pre.args if pre.is_and() else [pre])
        for c in conjuncts:
            if not c.is_equals():
                continue
            for term, value in (c.args, reversed(c.args)):
                if self._is_valued(term) and not self._object_terms(value):
                    pinned.setdefault(term, value)
        return pinned

    def _effects(self, eff: Effect, pinned: dict[FNode, FNode]) -> Iterable[Effect]:
        em = self.em
        cond = self.expr(eff.condition) if eff.is_conditional() else em.TRUE()
        kind, forall = eff.kind, eff.forall
        if not self._is_valued(eff.fluent):
            if self._object_terms(eff.fluent):  # unified-planning refuses it too
                raise VocabularyError(
                    f"object fluent inside the effect's fluent: {eff}"
                )
            fluent = self.expr(eff.fluent)
            if eff.value.is_bool_constant():
                yield Effect(fluent, eff.value, cond, kind, forall)
                return
            # p := e: true where e holds before the action, false where it does not.
            value = self.expr(eff.value)
            for new, holds in ((em.TRUE(), value), (em.FALSE(), em.Not(value))):
                yield Effect(fluent, new, em.And(cond, holds).simplify(), kind, forall)
            return
        values = self.values(eff.fluent.fluent().type)
        true, false = em.TRUE(), em.FALSE()
        if self._is_valued(eff.value):
            # f(x̄) := g(ȳ): for each v, g(ȳ) = v sets f(x̄, v) and g(ȳ) ≠ v clears it
            # (g(ȳ) = v is the atom g(ȳ, v), expanded when ȳ holds an object fluent).
            for v in values:
                source = self.expr(em.Equals(eff.value, v))
                target = self.atom(eff.fluent, v)
                yield Effect(
                    target, true, em.And(cond, source).simplify(), kind, forall
                )
                yield Effect(
                    target, false, em.And(cond, em.Not(source)).simplify(), kind, forall
                )
            return
        value = self.expr(eff.value)
        yield Effect(self.atom(eff.fluent, value), true, cond, kind, forall)
        old = pinned.get(eff.fluent)
        if old is not None and not forall:
            # The precondition fixes the old value: clearing it alone keeps one value true
            # (move(src, dst) deletes robot_at(src), as a Boolean domain would write it).
            if old != value:
                differ = em.Not(em.Equals(old, value)).simplify()
                clear = em.And(cond, differ).simplify()
                yield Effect(self.atom(eff.fluent, old), false, clear, kind, forall)
            return
        for v in values:
            if value.is_object_exp():
                if v == value:
                    continue
                clear = cond
            else:  # a parameter or variable: clear every other object
                clear = em.And(cond, em.Not(em.Equals(value, v))).simplify()
            yield Effect(self.atom(eff.fluent, v), false, clear, kind, forall)

    def _hidden(self, source: ContingentProblem) -> dict[FNode, list[FNode]]:
        """Return each hidden object-fluent term with the values its constraints name."""
        named: dict[FNode, list[FNode]] = {}
        literals = list(source.hidden_fluents)
        for group in source.oneof_constraints + source.or_constraints:
            literals.extend(group)
        for lit in literals:
            node = lit.arg(0) if lit.is_not() else lit
            if self._is_valued(node):
                raise VocabularyError(
                    f"hidden object fluent {node} without a value: name its values "
                    f"with Equals, e.g. oneof(Equals({node}, o1), Equals({node}, o2))"
                )
            if not node.is_equals():
                continue
            left, right = node.args
            term, value = (left, right) if self._is_valued(left) else (right, left)
            if not self._is_valued(term):
                continue
            bucket = named.setdefault(term, [])
            if value not in bucket:
                bucket.append(value)
        return named

    def _initial(self, hidden: dict[FNode, list[FNode]]) -> None:
        source, em = self.source, self.em
        explicit = source.explicit_initial_values
        for fluent in source.fluents:
            default = source.fluents_defaults.get(fluent)
            if default is None:
                if fluent.name in self.valued:
                    self._check_valued(fluent, explicit, hidden)
                continue
            if fluent.type.is_bool_type() and not default.bool_constant_value():
                continue
            domains = [list(source.objects(p.type)) for p in fluent.signature]
            for combo in itertools.product(*domains):
                term = em.FluentExp(fluent, combo)
                if term not in explicit and term not in hidden:
                    self._set(term, default)
        for term, value in explicit.items():
            if term not in hidden:
                self._set(term, value)

    def _check_valued(self, fluent: Fluent, explicit, hidden) -> None:  # type: ignore[no-untyped-def]
        """Refuse an object fluent with a term that has no initial value, known or hidden."""
        domains = [list(self.source.objects(p.type)) for p in fluent.signature]
        for combo in itertools.product(*domains):
            term = self.em.FluentExp(fluent, combo)
            if term not in explicit and term not in hidden:
                raise VocabularyError(
                    f"object fluent {term} has no initial value: set one, give "
                    f"{fluent.name} a default, or name its hidden values in a oneof "
                    f"of Equals({term}, ...)"
                )

    def _set(self, term: FNode, value: FNode) -> None:
        if self._is_valued(term):
            self.out.set_initial_value(self.atom(term, value), True)
        elif value.is_bool_constant() and value.bool_constant_value():
            self.out.set_initial_value(self.expr(term), True)

    def _constraints(self, hidden: dict[FNode, list[FNode]]) -> None:
        source, out = self.source, self.out
        assert isinstance(source, ContingentProblem)
        assert isinstance(out, ContingentProblem)

        def literal(lit: FNode) -> FNode:
            if lit.is_not():
                return self.em.Not(self.expr(lit.arg(0)))
            return self.expr(lit)

        groups = [[literal(x) for x in g] for g in source.oneof_constraints]
        for group in groups:
            out.add_oneof_initial_constraint(group)
        for group in source.or_constraints:
            out.add_or_initial_constraint([literal(x) for x in group])
        existing = {frozenset(g) for g in groups}
        for term, values in hidden.items():
            atoms = [self.atom(term, v) for v in values]
            if len(atoms) > 1 and frozenset(atoms) not in existing:
                out.add_oneof_initial_constraint(atoms)
        for lit in source.hidden_fluents:
            node = lit.arg(0) if lit.is_not() else lit
            if not self._is_valued(node) and not node.is_equals():
                out.hidden_fluents.add(literal(lit))
