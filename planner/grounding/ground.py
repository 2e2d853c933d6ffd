"""Ground a (contingent) planning problem into a compact propositional task.

unified-planning's grounder accepts only classical problems and folds hidden fluents away
as static (see ``notes/unified-planning.md``), so anchorplan grounds contingent problems
itself: parameters are bound by a join over the true instances of static predicates in the
precondition, the rest by type; atoms whose value is the same in every initial world and that
no action changes are folded into constants. What remains are the *dynamic* and *hidden* atoms,
one bit each in an ``int`` state.

The grounder reads a :class:`~planner.grounding.lifted.LiftedProblem`: :func:`ground_lifted`
takes one (as :mod:`planner.reading.lifted_builder` reads it from PDDL, without
unified-planning), :func:`ground` a unified-planning problem, through
:func:`planner.grounding.from_up.lifted_of`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from planner import formula as fm
from planner.formula import Formula, Test
from planner.grounding.lifted import (
    AtomKey,
    Expr,
    GroundingError,
    LiftedAction,
    LiftedEffect,
    LiftedProblem,
    show,
)

if TYPE_CHECKING:
    from unified_planning.model import Problem

__all__ = [
    "AtomKey",
    "GroundAction",
    "GroundTask",
    "GroundingError",
    "ground",
    "ground_lifted",
]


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
    def __init__(self, problem: LiftedProblem) -> None:
        self.problem = problem
        self.atom_index: dict[AtomKey, int] = {}
        self.atoms: list[AtomKey] = []
        self.hidden_keys = {key for key, _ in problem.hidden}
        self.hidden_names = {name for name, _ in self.hidden_keys}
        self.affected = {
            eff.atom[1] for action in problem.actions for eff in action.effects
        }
        self.init_true = set(problem.init) - self.hidden_keys
        self.static_names = set(problem.fluents) - self.affected
        self.static_instances: dict[str, list[tuple[str, ...]]] = {}
        # Sorted: bindings (hence atom and action order) must not follow string hashing.
        for name, args in sorted(self.init_true):
            if name in self.static_names:
                self.static_instances.setdefault(name, []).append(args)
        self._type_sets: dict[str, frozenset[str]] = {}

    def index_of(self, key: AtomKey) -> int:
        idx = self.atom_index.get(key)
        if idx is None:
            idx = len(self.atoms)
            self.atom_index[key] = idx
            self.atoms.append(key)
        return idx

    def is_static_known(self, key: AtomKey) -> bool:
        return key[0] in self.static_names and key not in self.hidden_keys

    def objects(self, type_name: str) -> tuple[str, ...]:
        return self.problem.objects_for(type_name)

    def ground(self, node: Expr, binding: dict[str, str]) -> Formula:
        kind = node[0]
        if kind == "atom":
            key = (node[1], tuple(self.arg(a, binding) for a in node[2]))
            if self.is_static_known(key):
                return fm.TRUE if key in self.init_true else fm.FALSE
            return fm.atom(self.index_of(key))
        if kind == "and":
            return fm.conjoin(self.ground(a, binding) for a in node[1])
        if kind == "or":
            return fm.disjoin(self.ground(a, binding) for a in node[1])
        if kind == "not":
            return fm.negate(self.ground(node[1], binding))
        if kind == "imply":
            return fm.disjoin(
                [
                    fm.negate(self.ground(node[1], binding)),
                    self.ground(node[2], binding),
                ]
            )
        if kind == "iff":
            a, b = self.ground(node[1], binding), self.ground(node[2], binding)
            return fm.disjoin(
                [fm.conjoin([a, b]), fm.conjoin([fm.negate(a), fm.negate(b)])]
            )
        if kind == "=":
            left, right = self.arg(node[1], binding), self.arg(node[2], binding)
            return fm.TRUE if left == right else fm.FALSE
        if kind == "const":
            return fm.TRUE if node[1] else fm.FALSE
        if kind in ("exists", "forall"):
            parts = [
                self.ground(node[2], {**binding, **values})
                for values in self.assignments(node[1])
            ]
            return fm.disjoin(parts) if kind == "exists" else fm.conjoin(parts)
        raise GroundingError(f"unsupported expression {show(node)}")

    def arg(self, node: Expr, binding: dict[str, str]) -> str:
        if node[0] == "o":
            return node[1]  # type: ignore[no-any-return]
        if node[0] in ("p", "v"):
            return binding[node[1]]
        raise GroundingError(f"unsupported argument {show(node)}")

    def assignments(
        self, variables: tuple[tuple[str, str], ...]
    ) -> Iterator[dict[str, str]]:
        names = [name for name, _ in variables]
        domains = [self.objects(kind) for _, kind in variables]
        for combo in itertools.product(*domains):
            yield dict(zip(names, combo, strict=True))

    def bindings(self, action: LiftedAction) -> Iterator[dict[str, str]]:
        """Bind parameters by joining static positive conjuncts, then by type."""
        params = list(action.parameters)
        types = dict(params)
        conjuncts: list[Expr] = []
        for pre in action.preconditions:
            conjuncts.extend(pre[1] if pre[0] == "and" else [pre])
        joins = []
        for c in conjuncts:
            name = c[1] if c[0] == "atom" else None
            if name in self.static_names and name not in self.hidden_names:
                if not any(a[0] == "p" for a in c[2]):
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
        instances = self.static_instances.get(first[1], [])
        for args in instances:
            new = dict(binding)
            ok = True
            for node, value in zip(first[2], args, strict=True):
                if node[0] == "p":
                    name = node[1]
                    if name in new and new[name] != value:
                        ok = False
                        break
                    if name not in new:
                        if value not in self._type_set(types[name]):
                            ok = False
                            break
                        new[name] = value
                elif node[0] == "o" and node[1] != value:
                    ok = False
                    break
            if ok:
                yield from self._join(rest, new, params, types)

    def _type_set(self, type_name: str) -> frozenset[str]:
        found = self._type_sets.get(type_name)
        if found is None:
            found = self._type_sets[type_name] = frozenset(self.objects(type_name))
        return found


def ground(problem: Problem) -> GroundTask:
    """Ground ``problem`` (a ``Problem`` or ``ContingentProblem``) into a :class:`GroundTask`.

    Object-valued fluents and true defaults are first rewritten into Boolean fluents
    (:mod:`planner.grounding.vocabulary`).

    Raises:
        GroundingError: for numeric fluents, durative actions and other unsupported
            features, and a formula nested deeper than
            :data:`~planner.grounding.depth.MAX_DEPTH` levels.
    """
    from planner.grounding.from_up import (
        lifted_of,  # unified-planning: only for its problems
    )

    return ground_lifted(lifted_of(problem))


def ground_lifted(problem: LiftedProblem) -> GroundTask:
    """Ground a :class:`~planner.grounding.lifted.LiftedProblem` into a :class:`GroundTask`.

    Raises:
        GroundingError: for an expression or an observation the grounder does not read.
    """
    g = _Grounder(problem)
    actions: list[GroundAction] = []
    for action in problem.actions:
        for binding in g.bindings(action):
            grounded = _ground_action(g, action, binding, len(actions))
            if grounded is not None:
                actions.append(grounded)
    goal = fm.conjoin(g.ground(goal, {}) for goal in problem.goals)
    init = 0
    for key in g.init_true:
        if key in g.atom_index:
            init |= 1 << g.atom_index[key]
    for key in sorted(g.hidden_keys):
        g.index_of(key)

    def literals(
        group: tuple[tuple[AtomKey, bool], ...],
    ) -> tuple[tuple[int, bool], ...]:
        return tuple((g.index_of(key), positive) for key, positive in group)

    hidden = tuple(sorted(g.atom_index[k] for k in g.hidden_keys))
    static_true = frozenset(k for k in g.init_true if g.is_static_known(k))
    return GroundTask(
        atoms=tuple(g.atoms),
        actions=tuple(actions),
        goal=goal,
        init=init,
        hidden=hidden,
        oneof=tuple(literals(c) for c in problem.oneof),
        disjunctions=tuple(literals(c) for c in problem.disjunctions),
        static_true=static_true,
        goal_test=fm.compile_test(goal),
        by_label={a.label: a.index for a in actions},
    )


def _ground_action(
    g: _Grounder, action: LiftedAction, binding: dict[str, str], index: int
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
            cond = fm.TRUE if eff.condition is None else g.ground(eff.condition, values)
            if cond == fm.FALSE:
                continue
            atom = eff.atom
            key = (atom[1], tuple(g.arg(a, values) for a in atom[2]))
            bit = 1 << g.index_of(key)
            c_add, c_del = (bit, 0) if eff.value else (0, bit)
            if cond == fm.TRUE:
                add, delete = add | c_add, delete | c_del
            else:
                conditional.append((cond, c_add, c_del))
    observes: list[int] = []
    observed = action.observed or ()
    for node in observed:
        node = node[1] if node[0] == "not" else node  # observing not p is observing p
        if node[0] != "atom":
            raise GroundingError(
                f"sensing action {action.name} observes {show(node)}, which is no fluent "
                "(observe a predicate's atom or an object fluent)"
            )
        key = (node[1], tuple(g.arg(a, binding) for a in node[2]))
        if not g.is_static_known(key):
            observes.append(g.index_of(key))
    if observed and not observes and not (add or delete or conditional):
        return None  # senses only constants and changes nothing: never of use
    args = tuple(binding[name] for name, _ in action.parameters)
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
    g: _Grounder, eff: LiftedEffect, binding: dict[str, str]
) -> Iterator[dict[str, str]]:
    if eff.forall:
        for values in g.assignments(eff.forall):
            yield {**binding, **values}
    else:
        yield binding
