"""The unified-planning side of a classical call: the problem, its compilations, plans back.

A query of a ground task becomes a unified-planning classical :class:`ClosedWorldProblem` (the
contingent problem without observations and uncertainty, the query's state as its initial
state); :func:`needed_compilations` finds, once per task, what the engine needs it compiled
by; :func:`mapped_back` turns a compiled plan back into the task's actions.
"""

from __future__ import annotations

from planner.lazy import configspace

configspace.defer()  # before the engine layer imports it

from unified_planning.engines import (  # noqa: E402
    CompilationKind,
    PlanGenerationResultStatus,
)
from unified_planning.model import Problem  # noqa: E402
from unified_planning.shortcuts import Compiler, OneshotPlanner  # noqa: E402

from planner.classical.engines import EngineLimitation  # noqa: E402

COMPILATIONS = (
    CompilationKind.GROUNDING,
    CompilationKind.QUANTIFIERS_REMOVING,
    CompilationKind.DISJUNCTIVE_CONDITIONS_REMOVING,
    CompilationKind.CONDITIONAL_EFFECTS_REMOVING,
    CompilationKind.NEGATIVE_CONDITIONS_REMOVING,
)
SOLVED = (
    PlanGenerationResultStatus.SOLVED_SATISFICING,
    PlanGenerationResultStatus.SOLVED_OPTIMALLY,
)


class ClosedWorldProblem(Problem):
    """A classical problem whose ``initial_values`` lists only the explicit (true) atoms.

    unified-planning's ``initial_values`` enumerates every grounding of every fluent (all object
    tuples for untyped predicates) and its PDDL writer calls it once per problem: seconds on the
    benchmark domains, for atoms that are false anyway. Every fluent defaults to false here, so
    the explicit values are the whole initial state under the closed-world assumption.
    """

    #: The problem kind, when known in advance (see :attr:`kind`).
    fixed_kind = None

    @property
    def initial_values(self):  # type: ignore[no-untyped-def,override]
        """Return the explicit initial values (all true atoms; the rest default to false)."""
        return self.explicit_initial_values

    @property
    def kind(self):  # type: ignore[no-untyped-def,override]
        """Return ``fixed_kind`` if set, else the kind unified-planning computes.

        unified-planning recomputes the kind (a walk over every action) each time it is
        asked, seven times per engine call; the queries of one task differ only in their
        boolean initial values, which do not change it, so it is computed once per task
        (and once per product of that task) before the children fork.
        """
        if self.fixed_kind is not None:
            return self.fixed_kind
        return super().kind


def mapped_back(steps, maps):  # type: ignore[no-untyped-def]
    """Yield the base action instances of compiled plan ``steps`` (auxiliary ones dropped)."""
    for step in steps:
        instance = step
        for back in reversed(maps):
            instance = back(instance)
            if instance is None:
                break  # an auxiliary action of a compilation
        if instance is not None:
            yield instance


def copy_base(base: Problem) -> Problem:
    """Return a copy of ``base`` with no initial value set (all false)."""
    copy = ClosedWorldProblem(base.name, base.environment)
    for fluent in base.fluents:
        copy.add_fluent(fluent, default_initial_value=False)
    copy.add_objects(base.all_objects)
    copy.add_actions(base.actions)
    for goal in base.goals:
        copy.add_goal(goal)
    return copy


def classical_base(problem: Problem) -> Problem:
    """Copy ``problem`` without observations, initial state or uncertainty.

    A sensing action with effects stays as an ordinary action with the same precondition
    and effects (in one known world its observation tells nothing); one without effects
    changes nothing and is left out.
    """
    from unified_planning.model import InstantaneousAction
    from unified_planning.model.action import SensingAction

    from planner.classical.effect_cases import split_cases

    base = ClosedWorldProblem(f"{problem.name}-classical", problem.environment)
    for fluent in problem.fluents:
        base.add_fluent(fluent, default_initial_value=False)
    base.add_objects(problem.all_objects)
    for action in problem.actions:
        if isinstance(action, SensingAction):
            if not action.effects:
                continue
            action = _without_observation(action)
        if isinstance(action, InstantaneousAction):
            base.add_actions(split_cases(action))  # what the translator grounds fast
        else:
            base.add_action(action)
    for goal in problem.goals:
        base.add_goal(goal)
    return base


def _without_observation(action):  # type: ignore[no-untyped-def]
    """Return an ordinary action with ``action``'s name, parameters, precondition, effects."""
    from collections import OrderedDict

    from unified_planning.model import InstantaneousAction

    params = OrderedDict((p.name, p.type) for p in action.parameters)
    plain = InstantaneousAction(action.name, params, action.environment)
    for pre in action.preconditions:
        plain.add_precondition(pre)
    for effect in action.effects:
        plain._add_effect_instance(effect.clone())
    return plain


def needed_compilations(
    base: Problem, up_engine: str, negated: str | None = None
) -> tuple[CompilationKind, ...]:
    """Return the compilations ``up_engine`` needs for ``base``'s kind (checked once).

    Args:
        base: the classical problem.
        up_engine: the unified-planning engine name.
        negated: a ground action whose precondition keeps a negation after static atoms
            are folded (``None``: none does); checked against what the engine handles.

    Raises:
        EngineLimitation: for negative preconditions the engine does not handle and no
            compilation removes, naming the action.
    """
    kinds: list[CompilationKind] = []
    problem = base
    with OneshotPlanner(name=up_engine) as planner:
        for kind in COMPILATIONS:
            if planner.supports(problem.kind):
                _check_lost_features(negated, kinds, planner, up_engine)
                return tuple(kinds)
            try:
                with Compiler(
                    problem_kind=problem.kind, compilation_kind=kind
                ) as compiler:
                    problem = compiler.compile(problem, kind).problem
            except Exception:  # a compiler that does not apply to this problem
                continue
            kinds.append(kind)
        _check_lost_features(negated, kinds, planner, up_engine)
    return tuple(kinds)


#: Features that grounding hides from the problem kind although the engine still meets them
#: (in unified-planning 1.3 a grounded ``(not (lit kitchen))`` does not count as a negative
#: condition, and pyperplan then fails on it), with the compilation that removes each.
_HIDDEN_BY_GROUNDING = {
    "NEGATIVE_CONDITIONS": (
        CompilationKind.NEGATIVE_CONDITIONS_REMOVING,
        "negative preconditions",
    ),
}


def _check_lost_features(negated, kinds, planner, up_engine: str) -> None:  # type: ignore[no-untyped-def]
    if negated is None:
        return
    supported = planner.supported_kind()
    for feature, (removal, words) in _HIDDEN_BY_GROUNDING.items():
        if feature in supported.features or removal in kinds:
            continue
        raise EngineLimitation(
            f"{up_engine} does not support {words} (action {negated}): "
            "use --engine fast-downward"
        )


def solve_compiled(problem: Problem, kinds, up_engine: str):  # type: ignore[no-untyped-def]
    """Compile ``problem`` by ``kinds`` and solve it; return the result and map-backs."""
    maps = []
    for kind in kinds:
        with Compiler(problem_kind=problem.kind, compilation_kind=kind) as compiler:
            compiled = compiler.compile(problem, kind)
        problem = compiled.problem
        maps.append(compiled.map_back_action_instance)
    with OneshotPlanner(name=up_engine) as planner:
        planner.skip_checks = True  # checked once, on the base problem
        return planner.solve(problem), maps


_PLAN_READER = None


def prepare_plan_reader() -> None:
    """Build one PDDL reader before forking, for the engines to parse their plan files.

    unified-planning's PDDL planners build a new ``PDDLReader`` (its whole pyparsing grammar,
    about 0.2 s) to read every plan file; a child forked after this inherits the built one.
    """
    global _PLAN_READER
    if _PLAN_READER is not None:
        return
    import unified_planning.engines.pddl_planner as pddl_planner
    from unified_planning.io import PDDLReader

    reader = PDDLReader()
    _PLAN_READER = reader

    def shared_reader(environment=None):  # type: ignore[no-untyped-def]
        return reader if environment in (None, reader._env) else PDDLReader(environment)

    pddl_planner.PDDLReader = shared_reader  # type: ignore[attr-defined,assignment]
