"""The k-world product of a classical problem: one engine call plans several worlds.

A classical call costs about 0.2 s of engine start-up (fast-downward's translator is a Python
process) however small the problem. The product problem lifts every fluent and action of the
base problem by one more parameter ``?world__`` of a fresh type; ``k`` world objects each carry
their own copy of the initial state and of the goal. The copies never interact (an action
instance touches the fluents of its own world only), so the product is solvable exactly when
every copy is, and the product plan, split by the world argument of its steps, is a valid plan
for each world. Measured on colorballs, eight worlds cost about 1.4 times one call.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence

from unified_planning.model import Fluent, InstantaneousAction, Problem
from unified_planning.model.walkers.identitydag import IdentityDagWalker

from planner.formula import Formula

#: The name of the world parameter and type added to everything (not a PDDL keyword).
WORLD = "world__"


class ProductError(ValueError):
    """The base problem has something the product cannot lift (e.g. a durative action)."""


class _AddWorld(IdentityDagWalker):
    """Rebuild an expression with the world parameter appended to every fluent."""

    def __init__(self, environment, fluents: dict[str, Fluent], world) -> None:  # type: ignore[no-untyped-def]
        super().__init__(environment)
        self._fluents = fluents
        self._world = world

    def walk_fluent_exp(self, expression, args, **kwargs):  # type: ignore[no-untyped-def]
        lifted = self._fluents[expression.fluent().name]
        return self.manager.FluentExp(lifted, (*args, self._world))


class WorldProduct:
    """The lifted product domain of ``base``; :meth:`problem` adds k worlds to it.

    Args:
        base: a classical problem of instantaneous actions over Boolean fluents.

    Raises:
        ProductError: if ``base`` has an action or fluent the product cannot lift.
    """

    def __init__(self, base: Problem) -> None:
        env = base.environment
        self.base = base
        self.environment = env
        self.world_type = env.type_manager.UserType(WORLD)
        self.fluents: dict[str, Fluent] = {}
        for fluent in base.fluents:
            if not fluent.type.is_bool_type():
                raise ProductError(f"fluent {fluent.name} is not Boolean")
            signature = OrderedDict((p.name, p.type) for p in fluent.signature)
            signature[WORLD] = self.world_type
            self.fluents[fluent.name] = Fluent(fluent.name, fluent.type, signature, env)
        self.actions: list[InstantaneousAction] = []
        for action in base.actions:
            if not isinstance(action, InstantaneousAction):
                raise ProductError(f"action {action.name} is not instantaneous")
            params = OrderedDict((p.name, p.type) for p in action.parameters)
            if WORLD in params:
                raise ProductError(f"action {action.name} has a parameter {WORLD}")
            params[WORLD] = self.world_type
            lifted = InstantaneousAction(action.name, params, env)
            walker = _AddWorld(env, self.fluents, lifted.parameter(WORLD))
            for pre in action.preconditions:
                lifted.add_precondition(walker.walk(pre))
            for effect in action.effects:
                if not effect.is_assignment():
                    raise ProductError(f"action {action.name} has a numeric effect")
                lifted.add_effect(
                    walker.walk(effect.fluent),
                    walker.walk(effect.value),
                    walker.walk(effect.condition),
                    forall=effect.forall,
                )
            self.actions.append(lifted)
        self._objects = {o.name: o for o in base.all_objects}

    def problem(
        self,
        name: str,
        initial: Sequence[Sequence[tuple[str, tuple[str, ...]]]],
        goals: Sequence[Formula],
        atoms: Sequence[tuple[str, tuple[str, ...]]],
        problem_class: type[Problem] = Problem,
    ) -> Problem:
        """Return the product problem of ``len(initial)`` worlds.

        Args:
            name: problem name.
            initial: per world, the true ground atoms ``(fluent, args)`` (closed world).
            goals: per world, the goal as a ground :mod:`planner.formula` formula over ``atoms``.
            atoms: the ground task's atom table (index -> ``(fluent, args)``).
            problem_class: the class to instantiate (a closed-world problem class).
        """
        from unified_planning.model import Object

        env = self.environment
        em = env.expression_manager
        problem = problem_class(name, env)
        for fluent in self.fluents.values():
            problem.add_fluent(fluent, default_initial_value=False)
        problem.add_objects(self.base.all_objects)
        worlds = [
            Object(f"{WORLD}{i}", self.world_type, env) for i in range(len(initial))
        ]
        problem.add_objects(worlds)
        problem.add_actions(self.actions)
        for world, true_atoms in zip(worlds, initial, strict=True):
            for fluent, args in true_atoms:
                node = em.FluentExp(
                    self.fluents[fluent], [*(self._objects[a] for a in args), world]
                )
                problem.set_initial_value(node, True)
        for world, goal in zip(worlds, goals, strict=True):
            problem.add_goal(self._formula(goal, world, atoms))
        return problem

    def _formula(self, f: Formula, world, atoms):  # type: ignore[no-untyped-def]
        em = self.environment.expression_manager
        tag = f[0]
        if tag == "T":
            return em.TRUE()
        if tag == "F":
            return em.FALSE()
        if tag == "atom":
            fluent, args = atoms[f[1]]
            return em.FluentExp(
                self.fluents[fluent], [*(self._objects[a] for a in args), world]
            )
        if tag == "not":
            return em.Not(self._formula(f[1], world, atoms))
        parts = [self._formula(g, world, atoms) for g in f[1]]
        return em.And(parts) if tag == "and" else em.Or(parts)


def world_of(parameters: Sequence[str]) -> tuple[int, tuple[str, ...]]:
    """Split a product action instance's argument names into (world index, base arguments).

    >>> world_of(["b", "c", "world__3"])
    (3, ('b', 'c'))
    """
    *args, world = parameters
    if not world.startswith(WORLD):
        raise ProductError(f"the last argument {world!r} is not a world object")
    return int(world[len(WORLD) :]), tuple(args)
