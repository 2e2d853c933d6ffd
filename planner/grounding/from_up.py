"""A unified-planning problem as the grounder reads it: :func:`lifted_of`.

Object-valued fluents, true defaults and Boolean fluents assigned an expression are first
rewritten into Boolean fluents (:mod:`planner.grounding.vocabulary`); what stays outside the
planner's vocabulary is named in a :class:`~planner.grounding.lifted.GroundingError`.
"""

from __future__ import annotations

from unified_planning.model import FNode, Problem
from unified_planning.model.action import InstantaneousAction, SensingAction

from planner.grounding.depth import deepest
from planner.grounding.lifted import (
    FALSE,
    TRUE,
    AtomKey,
    Expr,
    GroundingError,
    LiftedAction,
    LiftedEffect,
    LiftedProblem,
    Literal,
)
from planner.grounding.vocabulary import VocabularyError, to_boolean

#: Problem features outside the planner, with the ``Problem`` attribute that holds them.
_OUTSIDE = (
    ("durative actions", "durative_actions"),
    ("quality metrics (the planner does not optimise)", "quality_metrics"),
    ("timed effects", "timed_effects"),
    ("timed goals", "timed_goals"),
    ("trajectory constraints", "trajectory_constraints"),
)


def boolean_problem(problem: Problem) -> Problem:
    """Return ``problem`` in Boolean fluents (:func:`planner.grounding.vocabulary.to_boolean`).

    Raises:
        GroundingError: for a feature outside the planner (durative actions, quality
            metrics, timed effects or goals, trajectory constraints), a use of
            object-valued fluents the rewriting does not cover, or a formula nested
            deeper than :data:`~planner.grounding.depth.MAX_DEPTH` levels.
    """
    too_deep = deepest(problem)  # before anything recurses over the formulas
    if too_deep is not None:
        raise GroundingError(too_deep)
    for feature, attribute in _OUTSIDE:
        present = getattr(problem, attribute, None)
        if present is not None and list(present):
            raise GroundingError(f"{feature} are not supported")
    try:
        return to_boolean(problem)
    except VocabularyError as error:
        raise GroundingError(str(error)) from None


def lifted_of(problem: Problem) -> LiftedProblem:
    """Return ``problem`` (a ``Problem`` or ``ContingentProblem``) as a lifted problem.

    Raises:
        GroundingError: for numeric fluents, durative actions, an action that is not
            instantaneous, an effect that is not Boolean, and other unsupported features.
    """
    problem = boolean_problem(problem)
    for fl in problem.fluents:
        if not fl.type.is_bool_type():
            raise GroundingError(
                f"fluent {fl.name} is not Boolean but {fl.type} (numeric planning)"
            )
        default = problem.fluents_defaults.get(fl)
        if default is not None and default.bool_constant_value():
            raise GroundingError(f"fluent {fl.name} defaults to true")
    init: set[AtomKey] = set()
    for fl, value in problem.explicit_initial_values.items():
        if not value.is_bool_constant():
            raise GroundingError(f"non-Boolean initial value for {fl}")
        if value.bool_constant_value():
            init.add(_key(fl))
    types = {t.name: t for t in problem.user_types}
    groups = [
        *getattr(problem, "oneof_constraints", ()),
        *getattr(problem, "or_constraints", ()),
    ]
    hidden = [
        *(getattr(problem, "hidden_fluents", ()) or ()),
        *(h for g in groups for h in g),
    ]
    return LiftedProblem(
        name=problem.name,
        objects=tuple(o.name for o in problem.all_objects),
        objects_of={
            name: tuple(o.name for o in problem.objects(t)) for name, t in types.items()
        },
        fluents=tuple(fl.name for fl in problem.fluents),
        actions=tuple(_action(problem, action) for action in problem.actions),
        init=frozenset(init),
        hidden=frozenset(_literal(h) for h in hidden),
        oneof=tuple(
            tuple(_literal(h) for h in g)
            for g in getattr(problem, "oneof_constraints", ())
        ),
        disjunctions=tuple(
            tuple(_literal(h) for h in g)
            for g in getattr(problem, "or_constraints", ())
        ),
        goals=tuple(_expr(goal) for goal in problem.goals),
    )


def _action(problem: Problem, action) -> LiftedAction:  # type: ignore[no-untyped-def]
    if not isinstance(action, InstantaneousAction):
        raise GroundingError(f"action {action.name} is not instantaneous")
    observed = None
    if isinstance(action, SensingAction):  # a 0-ary Fluent given as it is, too
        nodes = problem.environment.expression_manager.auto_promote(
            action.observed_fluents
        )
        for node in nodes:
            atom = node.arg(0) if node.is_not() else node
            if not atom.is_fluent_exp():
                raise GroundingError(
                    f"sensing action {action.name} observes {atom}, which is no fluent "
                    "(observe a predicate's atom or an object fluent)"
                )
        observed = tuple(_expr(node) for node in nodes)
    effects = []
    for eff in action.effects:
        if not eff.value.is_bool_constant():
            raise GroundingError(f"non-Boolean effect in {action.name}")
        effects.append(
            LiftedEffect(
                _expr(eff.fluent),
                eff.value.bool_constant_value(),
                _expr(eff.condition) if eff.is_conditional() else None,
                tuple((v.name, v.type.name) for v in eff.forall),
            )
        )
    return LiftedAction(
        name=action.name,
        parameters=tuple((p.name, p.type.name) for p in action.parameters),
        preconditions=tuple(_expr(p) for p in action.preconditions),
        effects=tuple(effects),
        observed=observed,
    )


def _key(node: FNode) -> AtomKey:
    return node.fluent().name, tuple(a.object().name for a in node.args)


def _literal(node: FNode) -> Literal:
    atom = node.arg(0) if node.is_not() else node
    if not atom.is_fluent_exp():
        raise GroundingError(f"a hidden fact {node} that is no fluent")
    return _key(atom), not node.is_not()


def _expr(node: FNode) -> Expr:
    """Return a unified-planning expression of the Boolean vocabulary as a lifted one."""
    if node.is_fluent_exp():
        return ("atom", node.fluent().name, tuple(_arg(a) for a in node.args))
    if node.is_and() or node.is_or():
        return ("and" if node.is_and() else "or", tuple(_expr(a) for a in node.args))
    if node.is_not():
        return ("not", _expr(node.arg(0)))
    if node.is_implies() or node.is_iff():
        kind = "imply" if node.is_implies() else "iff"
        return (kind, _expr(node.arg(0)), _expr(node.arg(1)))
    if node.is_equals():
        return ("=", _arg(node.arg(0)), _arg(node.arg(1)))
    if node.is_bool_constant():
        return TRUE if node.bool_constant_value() else FALSE
    if node.is_exists() or node.is_forall():
        variables = tuple((v.name, v.type.name) for v in node.variables())
        return (
            "exists" if node.is_exists() else "forall",
            variables,
            _expr(node.arg(0)),
        )
    raise GroundingError(f"unsupported expression {node}")


def _arg(node: FNode) -> Expr:
    if node.is_object_exp():
        return ("o", node.object().name)
    if node.is_parameter_exp():
        return ("p", node.parameter().name)
    if node.is_variable_exp():
        return ("v", node.variable().name)
    raise GroundingError(f"unsupported argument {node}")
