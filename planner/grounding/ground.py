"""Ground a unified-planning (contingent) problem into a compact propositional task.

unified-planning's grounder accepts only classical problems and folds hidden fluents away
as static (see ``notes/unified-planning.md``), so anchorplan grounds contingent problems
itself: parameters are bound by a join over the true instances of static predicates in the
precondition, the rest by type; atoms whose value is the same in every initial world and that
no action changes are folded into constants. What remains are the *dynamic* and *hidden* atoms,
one bit each in an ``int`` state.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass, field

from unified_planning.model import FNode, Problem
from unified_planning.model.action import InstantaneousAction, SensingAction

from planner import formula as fm
from planner.formula import Formula, Test
from planner.grounding.depth import deepest
from planner.grounding.vocabulary import VocabularyError, to_boolean

AtomKey = tuple[str, tuple[str, ...]]  # (fluent name, object names)


class GroundingError(ValueError):
    """The problem uses a feature the contingent planner does not support."""


@dataclass(frozen=True, slots=True)
class GroundAction:
    """A ground action; a sensing action has ``observes`` (atom indices), and may have effects.

    A sensing action applies its effects, like any action, and then observes: the outcome is
    the values of the ``observes`` atoms in the state after its effects.

    Attributes:
        name: the action's name, lower case.
        args: the objects bound to its parameters.
        pre: the precondition formula.
        add: atoms set unconditionally.
        delete: atoms cleared unconditionally.
        conditional: ``(condition, add mask, delete mask)`` triples.
        observes: atoms whose values the action senses.
        index: position in :attr:`GroundTask.actions`.
    """

    name: str
    args: tuple[str, ...]
    pre: Formula
    add: int
    delete: int
    conditional: tuple[tuple[Formula, int, int], ...]
    observes: tuple[int, ...]
    index: int
    test: Test = field(repr=False, compare=False, hash=False, default=lambda s: True)
    cond_tests: tuple[Test, ...] = field(
        repr=False, compare=False, hash=False, default=()
    )

    @property
    def label(self) -> str:
        """Return ``"name arg1 arg2"`` (the plan-text form)."""
        return " ".join((self.name, *self.args))

    @property
    def is_sensing(self) -> bool:
        """Return whether the action senses something."""
        return bool(self.observes)

    @property
    def has_effects(self) -> bool:
        """Return whether the action may change a state."""
        return bool(self.add or self.delete or self.conditional)

    @property
    def is_classical(self) -> bool:
        """Return whether a classical plan (one known world) may use the action.

        Every ordinary action, and a sensing action with effects: in a known world its
        observation tells nothing, but its effects are those of an ordinary action.
        """
        return not self.observes or self.has_effects

    def observation(self, state: int) -> tuple[bool, ...]:
        """Return what the action observes when taken in ``state`` (after its effects)."""
        after = self.apply(state) if self.has_effects else state
        return tuple(bool(after >> a & 1) for a in self.observes)

    def apply(self, state: int) -> int:
        """Return the successor state (deletes first, then adds, PDDL semantics)."""
        add, delete = self.add, self.delete
        for test, (_, c_add, c_del) in zip(
            self.cond_tests, self.conditional, strict=True
        ):
            if test(state):
                add |= c_add
                delete |= c_del
        return (state & ~delete) | add


@dataclass(frozen=True, slots=True)
class GroundTask:
    """A grounded problem: atoms, actions, goal, the known part of the initial state.

    Attributes:
        atoms: the atom of each bit, ``(fluent, objects)``.
        actions: ground actions (ordinary and sensing), indexed by ``GroundAction.index``.
        goal: the goal formula.
        init: the bits set in every initial world (known true, non-hidden atoms).
        hidden: hidden atom indices (their value differs between initial worlds).
        oneof: ``oneof`` constraints as tuples of ``(atom, positive)`` literals.
        disjunctions: ``or`` constraints (``unknown`` is ``or(p, not p)``).
        static_true: folded atoms that hold in every state (for reconstructing problems).
    """

    atoms: tuple[AtomKey, ...]
    actions: tuple[GroundAction, ...]
    goal: Formula
    init: int
    hidden: tuple[int, ...]
    oneof: tuple[tuple[tuple[int, bool], ...], ...]
    disjunctions: tuple[tuple[tuple[int, bool], ...], ...]
    static_true: frozenset[AtomKey]
    goal_test: Test = field(
        repr=False, compare=False, hash=False, default=lambda s: True
    )
    by_label: dict[str, int] = field(
        repr=False, compare=False, hash=False, default_factory=dict
    )

    def atom_label(self, index: int) -> str:
        """Return ``"fluent obj1 obj2"`` for atom ``index``."""
        name, args = self.atoms[index]
        return " ".join((name, *args))

    def state_atoms(self, state: int) -> list[AtomKey]:
        """Return the atoms set in ``state``."""
        return [self.atoms[i] for i in range(len(self.atoms)) if state >> i & 1]


class _Grounder:
    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.atom_index: dict[AtomKey, int] = {}
        self.atoms: list[AtomKey] = []
        self.objects_of: dict[str, list[str]] = {}
        for t in problem.user_types:
            self.objects_of[t.name] = [o.name for o in problem.objects(t)]
        self.all_objects = [o.name for o in problem.all_objects]
        hidden_keys = {self.key_of(_strip_not(h)) for h in _hidden_literals(problem)}
        self.hidden_keys = hidden_keys
        self.hidden_names = {name for name, _ in hidden_keys}
        affected: set[str] = set()
        for action in problem.actions:
            for eff in action.effects:
                affected.add(eff.fluent.fluent().name)
        self.affected = affected
        for fl in problem.fluents:
            if not fl.type.is_bool_type():
                raise GroundingError(
                    f"fluent {fl.name} is not Boolean but {fl.type} (numeric planning)"
                )
            default = problem.fluents_defaults.get(fl)
            if default is not None and default.bool_constant_value():
                raise GroundingError(f"fluent {fl.name} defaults to true")
        init_true: set[AtomKey] = set()
        for fl, value in problem.explicit_initial_values.items():
            if not value.is_bool_constant():
                raise GroundingError(f"non-Boolean initial value for {fl}")
            if value.bool_constant_value():
                init_true.add(self.key_of(fl))
        self.init_true = init_true - hidden_keys
        static_names = {fl.name for fl in problem.fluents} - affected
        self.static_names = static_names
        self.static_instances: dict[str, list[tuple[str, ...]]] = {}
        # Sorted: bindings (hence atom and action order) must not follow string hashing.
        for name, args in sorted(self.init_true):
            if name in static_names:
                self.static_instances.setdefault(name, []).append(args)

    def key_of(self, node: FNode) -> AtomKey:
        return (node.fluent().name, tuple(a.object().name for a in node.args))

    def index_of(self, key: AtomKey) -> int:
        idx = self.atom_index.get(key)
        if idx is None:
            idx = len(self.atoms)
            self.atom_index[key] = idx
            self.atoms.append(key)
        return idx

    def is_static_known(self, key: AtomKey) -> bool:
        return key[0] in self.static_names and key not in self.hidden_keys

    def objects(self, type_name: str) -> list[str]:
        return self.objects_of.get(type_name, self.all_objects)

    def ground(self, node: FNode, binding: dict[str, str]) -> Formula:
        if node.is_fluent_exp():
            key = (node.fluent().name, tuple(self.arg(a, binding) for a in node.args))
            if self.is_static_known(key):
                return fm.TRUE if key in self.init_true else fm.FALSE
            return fm.atom(self.index_of(key))
        if node.is_and():
            return fm.conjoin(self.ground(a, binding) for a in node.args)
        if node.is_or():
            return fm.disjoin(self.ground(a, binding) for a in node.args)
        if node.is_not():
            return fm.negate(self.ground(node.arg(0), binding))
        if node.is_implies():
            return fm.disjoin(
                [
                    fm.negate(self.ground(node.arg(0), binding)),
                    self.ground(node.arg(1), binding),
                ]
            )
        if node.is_iff():
            a, b = self.ground(node.arg(0), binding), self.ground(node.arg(1), binding)
            return fm.disjoin(
                [fm.conjoin([a, b]), fm.conjoin([fm.negate(a), fm.negate(b)])]
            )
        if node.is_equals():
            left, right = (self.arg(a, binding) for a in node.args)
            return fm.TRUE if left == right else fm.FALSE
        if node.is_bool_constant():
            return fm.TRUE if node.bool_constant_value() else fm.FALSE
        if node.is_exists() or node.is_forall():
            parts = []
            for values in self.assignments(node.variables()):
                parts.append(self.ground(node.arg(0), {**binding, **values}))
            return fm.disjoin(parts) if node.is_exists() else fm.conjoin(parts)
        raise GroundingError(f"unsupported expression {node}")

    def arg(self, node: FNode, binding: dict[str, str]) -> str:
        if node.is_object_exp():
            return node.object().name
        if node.is_parameter_exp():
            return binding[node.parameter().name]
        if node.is_variable_exp():
            return binding[node.variable().name]
        raise GroundingError(f"unsupported argument {node}")

    def assignments(self, variables) -> Iterator[dict[str, str]]:  # type: ignore[no-untyped-def]
        names = [v.name for v in variables]
        domains = [self.objects(v.type.name) for v in variables]
        for combo in itertools.product(*domains):
            yield dict(zip(names, combo, strict=True))

    def bindings(self, action: InstantaneousAction) -> Iterator[dict[str, str]]:
        """Bind parameters by joining static positive conjuncts, then by type."""
        params = [(p.name, p.type.name) for p in action.parameters]
        types = dict(params)
        conjuncts: list[FNode] = []
        for pre in action.preconditions:
            conjuncts.extend(pre.args if pre.is_and() else [pre])
        joins = []
        for c in conjuncts:
            name = c.fluent().name if c.is_fluent_exp() else None
            if name in self.static_names and name not in self.hidden_names:
                if not any(a.is_parameter_exp() for a in c.args):
                    continue
                joins.append(c)
        yield from self._join(joins, {}, params, types)

    def _join(self, joins, binding, params, types):  # type: ignore[no-untyped-def]
        if not joins:
            free = [(n, t) for n, t in params if n not in binding]
            domains = [self.objects(t) for _, t in free]
            for combo in itertools.product(*domains):
                yield {**binding, **dict(zip((n for n, _ in free), combo, strict=True))}
            return
        first, rest = joins[0], joins[1:]
        instances = self.static_instances.get(first.fluent().name, [])
        for args in instances:
            new = dict(binding)
            ok = True
            for node, value in zip(first.args, args, strict=True):
                if node.is_parameter_exp():
                    name = node.parameter().name
                    if name in new and new[name] != value:
                        ok = False
                        break
                    if name not in new:
                        if value not in self._type_set(types[name]):
                            ok = False
                            break
                        new[name] = value
                elif node.is_object_exp() and node.object().name != value:
                    ok = False
                    break
            if ok:
                yield from self._join(rest, new, params, types)

    def _type_set(self, type_name: str) -> frozenset[str]:
        cache = self.__dict__.setdefault("_type_sets", {})
        if type_name not in cache:
            cache[type_name] = frozenset(self.objects(type_name))
        return cache[type_name]


def _strip_not(node: FNode) -> FNode:
    return node.arg(0) if node.is_not() else node


def _hidden_literals(problem: Problem) -> list[FNode]:
    hidden = list(getattr(problem, "hidden_fluents", ()) or ())
    for group in list(getattr(problem, "oneof_constraints", ())) + list(
        getattr(problem, "or_constraints", ())
    ):
        hidden.extend(group)
    return hidden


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
            metrics, timed effects or goals, trajectory constraints), or a use of
            object-valued fluents the rewriting does not cover.
    """
    for feature, attribute in _OUTSIDE:
        present = getattr(problem, attribute, None)
        if present is not None and list(present):
            raise GroundingError(f"{feature} are not supported")
    try:
        return to_boolean(problem)
    except VocabularyError as error:
        raise GroundingError(str(error)) from None


def ground(problem: Problem) -> GroundTask:
    """Ground ``problem`` (a ``Problem`` or ``ContingentProblem``) into a :class:`GroundTask`.

    Object-valued fluents and true defaults are first rewritten into Boolean fluents
    (:mod:`planner.grounding.vocabulary`).

    Raises:
        GroundingError: for numeric fluents, durative actions and other unsupported
            features, and a formula nested deeper than
            :data:`~planner.grounding.depth.MAX_DEPTH` levels.
    """
    too_deep = deepest(problem)  # before anything recurses over the formulas
    if too_deep is not None:
        raise GroundingError(too_deep)
    problem = boolean_problem(problem)
    g = _Grounder(problem)
    actions: list[GroundAction] = []
    for action in problem.actions:
        if not isinstance(action, InstantaneousAction):
            raise GroundingError(f"action {action.name} is not instantaneous")
        observed = (  # a 0-ary Fluent given as it is, too
            problem.environment.expression_manager.auto_promote(
                action.observed_fluents
            )
            if isinstance(action, SensingAction)
            else []
        )
        for binding in g.bindings(action):
            grounded = _ground_action(g, action, binding, observed, len(actions))
            if grounded is not None:
                actions.append(grounded)
    goal = fm.conjoin(g.ground(goal, {}) for goal in problem.goals)
    init = 0
    for key in g.init_true:
        if key in g.atom_index:
            init |= 1 << g.atom_index[key]
    for key in sorted(g.hidden_keys):
        g.index_of(key)

    def literals(group: list[FNode]) -> tuple[tuple[int, bool], ...]:
        return tuple(
            (g.index_of(g.key_of(_strip_not(n))), not n.is_not()) for n in group
        )

    oneof = tuple(literals(c) for c in getattr(problem, "oneof_constraints", ()))
    disj = tuple(literals(c) for c in getattr(problem, "or_constraints", ()))
    hidden = tuple(sorted(g.atom_index[k] for k in g.hidden_keys))
    static_true = frozenset(k for k in g.init_true if g.is_static_known(k))
    task = GroundTask(
        atoms=tuple(g.atoms),
        actions=tuple(actions),
        goal=goal,
        init=init,
        hidden=hidden,
        oneof=oneof,
        disjunctions=disj,
        static_true=static_true,
        goal_test=fm.compile_test(goal),
        by_label={a.label: a.index for a in actions},
    )
    return task


def _ground_action(  # type: ignore[no-untyped-def]
    g: _Grounder, action, binding: dict[str, str], observed, index: int
) -> GroundAction | None:
    """Return the ground instance of ``action`` under ``binding``, or None if it is of no use.

    None for a precondition that is false, and for a sensing action that observes only
    constants and has no effect.
    """
    pre = fm.conjoin(g.ground(p, binding) for p in action.preconditions)
    if pre == fm.FALSE:
        return None
    add = delete = 0
    conditional: list[tuple[Formula, int, int]] = []
    for eff in action.effects:
        for values in _effect_bindings(g, eff, binding):
            cond = (
                g.ground(eff.condition, values)
                if eff.is_conditional()
                else fm.TRUE
            )
            if cond == fm.FALSE:
                continue
            if not eff.value.is_bool_constant():
                raise GroundingError(f"non-Boolean effect in {action.name}")
            key = (
                eff.fluent.fluent().name,
                tuple(g.arg(a, values) for a in eff.fluent.args),
            )
            bit = 1 << g.index_of(key)
            c_add, c_del = (
                (bit, 0) if eff.value.bool_constant_value() else (0, bit)
            )
            if cond == fm.TRUE:
                add, delete = add | c_add, delete | c_del
            else:
                conditional.append((cond, c_add, c_del))
    observes: list[int] = []
    for node in observed:
        node = _strip_not(node)  # observing not p is observing p
        if not node.is_fluent_exp():
            raise GroundingError(
                f"sensing action {action.name} observes {node}, which is no fluent "
                "(observe a predicate's atom or an object fluent)"
            )
        key = (node.fluent().name, tuple(g.arg(a, binding) for a in node.args))
        if not g.is_static_known(key):
            observes.append(g.index_of(key))
    if observed and not observes and not (add or delete or conditional):
        return None  # senses only constants and changes nothing: never of use
    args = tuple(binding[p.name] for p in action.parameters)
    return GroundAction(
        name=action.name.lower(),
        args=args,
        pre=pre,
        add=add,
        delete=delete,
        conditional=tuple(conditional),
        observes=tuple(observes),
        index=index,
        test=fm.compile_test(pre),
        cond_tests=tuple(fm.compile_test(c) for c, _, _ in conditional),
    )


def _effect_bindings(
    g: _Grounder, eff, binding: dict[str, str]
) -> Iterator[dict[str, str]]:  # type: ignore[no-untyped-def]
    if eff.is_forall():
        for values in g.assignments(eff.forall):
            yield {**binding, **values}
    else:
        yield binding
