"""Small random contingent problems and a brute-force AND-OR search over their belief space.

A :class:`RandomProblem` is propositional: visible atoms with known initial values, at most
four hidden atoms tied by ``oneof`` / ``or`` / ``unknown`` constraints (at most 2^4 initial
worlds), ordinary and sensing actions with literal preconditions (negative ones too),
unconditional and conditional effects, and a goal of literals. :func:`generate` draws one
from a seed. It is written out as PDDL text or built as a unified-planning
``ContingentProblem``, so the planner reads it the way a user gives it.

The semantics here are written from the definitions, sharing no code with the planner: an
action applies where its precondition holds, every effect's condition is read in the state
before it, deletes apply before adds; a sensing action applies its effects and then observes
the state they leave. :func:`brute_force` explores every belief reachable from the initial
one (a set of states) and computes the least fixpoint of "the goal holds in every state, or
some applicable action leads only to such beliefs": exactly whether a finite conditional plan
exists. :func:`runs` executes a plan world by world with the same semantics.

``python -m tests.planner.random_contingent --first-seed S --count N`` prints the tally of
the planner against brute force over seeds ``S .. S+N-1``.
"""

from __future__ import annotations

import argparse
import itertools
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

#: Reachable beliefs :func:`brute_force` may explore before it declines a problem.
MAX_BELIEFS = 20_000


@dataclass(frozen=True, slots=True)
class Lit:
    """A literal: ``atom`` or its negation."""

    atom: str
    positive: bool = True

    def holds(self, state: frozenset[str]) -> bool:
        """Return whether the literal holds in ``state`` (its true atoms)."""
        return (self.atom in state) == self.positive

    def pddl(self) -> str:
        """Return the literal in PDDL."""
        return f"({self.atom})" if self.positive else f"(not ({self.atom}))"


@dataclass(frozen=True, slots=True)
class Effect:
    """Set ``literal`` (an add, or a delete when negative) where ``condition`` held before."""

    condition: tuple[Lit, ...]
    literal: Lit


@dataclass(frozen=True, slots=True)
class Act:
    """A ground action; a sensing action has ``observes``."""

    name: str
    pre: tuple[Lit, ...]
    effects: tuple[Effect, ...]
    observes: tuple[str, ...] = ()

    def applies(self, state: frozenset[str]) -> bool:
        """Return whether the precondition holds in ``state``."""
        return all(lit.holds(state) for lit in self.pre)

    def apply(self, state: frozenset[str]) -> frozenset[str]:
        """Return the successor of ``state``: conditions read before, deletes then adds."""
        fired = [e.literal for e in self.effects if all(c.holds(state) for c in e.condition)]
        deletes = {lit.atom for lit in fired if not lit.positive}
        adds = {lit.atom for lit in fired if lit.positive}
        return frozenset((state - deletes) | adds)

    def observe(self, state: frozenset[str]) -> tuple[bool, ...]:
        """Return the outcome in ``state`` (the state after the effects)."""
        return tuple(atom in state for atom in self.observes)


@dataclass(frozen=True, slots=True)
class RandomProblem:
    """A small contingent problem; see the module docstring."""

    seed: int
    visible: tuple[str, ...]
    hidden: tuple[str, ...]
    init: frozenset[str]
    oneof: tuple[tuple[Lit, ...], ...]
    disjunctions: tuple[tuple[Lit, ...], ...]
    unknown: tuple[str, ...]
    actions: tuple[Act, ...]
    goal: tuple[Lit, ...]

    def __post_init__(self) -> None:
        constrained = {lit.atom for c in (*self.oneof, *self.disjunctions) for lit in c}
        if set(self.hidden) != constrained | set(self.unknown):
            raise ValueError("every hidden atom is in a constraint, and only those")
        if len(self.hidden) > 4:
            raise ValueError("at most four hidden atoms (2^4 worlds)")

    def worlds(self) -> list[frozenset[str]]:
        """Return the initial states: the hidden assignments the constraints admit."""
        out = []
        for values in itertools.product((False, True), repeat=len(self.hidden)):
            state = self.init | {h for h, v in zip(self.hidden, values, strict=True) if v}
            if all(sum(lit.holds(state) for lit in c) == 1 for c in self.oneof) and all(
                any(lit.holds(state) for lit in c) for c in self.disjunctions
            ):
                out.append(frozenset(state))
        return out

    def goal_holds(self, state: frozenset[str]) -> bool:
        """Return whether the goal holds in ``state``."""
        return all(lit.holds(state) for lit in self.goal)

    def constants(self) -> set[str]:
        """Return the visible atoms no action changes (known in every state)."""
        written = {e.literal.atom for a in self.actions for e in a.effects}
        return set(self.visible) - written

    def action(self, label: str) -> Act | None:
        """Return the action named ``label``, if any."""
        return next((a for a in self.actions if a.name == label), None)

    def pddl(self) -> tuple[str, str]:
        """Return the (domain, problem) PDDL texts, in unified-planning's dialect."""
        atoms = " ".join(f"({a})" for a in (*self.visible, *self.hidden))
        lines = [
            f"(define (domain rand{self.seed})",
            "  (:requirements :strips :negative-preconditions :conditional-effects"
            " :contingent)",
            f"  (:predicates {atoms})",
        ]
        for a in self.actions:
            lines.append(f"  (:action {a.name}")
            lines.append("    :parameters ()")
            lines.append(f"    :precondition (and {' '.join(lit.pddl() for lit in a.pre)})")
            effects = []
            for e in a.effects:
                if e.condition:
                    cond = " ".join(c.pddl() for c in e.condition)
                    effects.append(f"(when (and {cond}) {e.literal.pddl()})")
                else:
                    effects.append(e.literal.pddl())
            if effects:
                lines.append(f"    :effect (and {' '.join(effects)})")
            if a.observes:
                observed = " ".join(f"({o})" for o in a.observes)
                lines.append(f"    :observe (and {observed})")
            lines[-1] += ")"
        lines[-1] += ")"
        init = [f"({v})" for v in self.visible if v in self.init]
        init += [
            "(oneof " + " ".join(lit.pddl() for lit in c) + ")" for c in self.oneof
        ]
        init += [
            "(or " + " ".join(lit.pddl() for lit in c) + ")" for c in self.disjunctions
        ]
        init += [f"(unknown ({h}))" for h in self.unknown]
        problem = (
            f"(define (problem rand{self.seed}-p) (:domain rand{self.seed})\n"
            f"  (:init {' '.join(init)})\n"
            f"  (:goal (and {' '.join(lit.pddl() for lit in self.goal)})))\n"
        )
        return "\n".join(lines) + "\n", problem

    def built(self):  # type: ignore[no-untyped-def]
        """Return the problem as a unified-planning ``ContingentProblem``."""
        from unified_planning.model import ContingentProblem
        from unified_planning.model.action import SensingAction
        from unified_planning.shortcuts import (
            And,
            BoolType,
            Fluent,
            InstantaneousAction,
            Not,
        )

        fluents = {a: Fluent(a, BoolType()) for a in (*self.visible, *self.hidden)}
        problem = ContingentProblem(f"rand{self.seed}")
        for f in fluents.values():
            problem.add_fluent(f, default_initial_value=False)

        def expr(lit: Lit):  # type: ignore[no-untyped-def]
            node = fluents[lit.atom]()
            return node if lit.positive else Not(node)

        for a in self.actions:
            action = SensingAction(a.name) if a.observes else InstantaneousAction(a.name)
            if a.pre:
                action.add_precondition(And(*(expr(lit) for lit in a.pre)))
            for e in a.effects:
                condition = And(*(expr(c) for c in e.condition)) if e.condition else True
                action.add_effect(
                    fluents[e.literal.atom](), e.literal.positive, condition=condition
                )
            for o in a.observes:
                action.add_observed_fluent(fluents[o]())
            problem.add_action(action)
        for v in self.visible:
            problem.set_initial_value(fluents[v](), v in self.init)
        for c in self.oneof:
            problem.add_oneof_initial_constraint([expr(lit) for lit in c])
        for c in self.disjunctions:
            problem.add_or_initial_constraint([expr(lit) for lit in c])
        for h in self.unknown:
            problem.add_unknown_initial_constraint(fluents[h]())
        for lit in self.goal:
            problem.add_goal(expr(lit))
        return problem


def _lits(rng: np.random.Generator, atoms: list[str], k: int, neg: float) -> tuple[Lit, ...]:
    chosen = rng.choice(len(atoms), size=min(k, len(atoms)), replace=False)
    return tuple(Lit(atoms[i], bool(rng.random() >= neg)) for i in sorted(chosen))


def generate(seed: int) -> RandomProblem:
    """Return the random problem of ``seed`` (the same one for the same seed).

    >>> generate(3) == generate(3)
    True
    """
    rng = np.random.default_rng(seed)
    visible = [f"v{i}" for i in range(int(rng.integers(1, 4)))]
    hidden = [f"h{i}" for i in range(int(rng.integers(1, 5)))]
    atoms = visible + hidden
    oneof: list[tuple[Lit, ...]] = []
    disjunctions: list[tuple[Lit, ...]] = []
    unknown: list[str] = []
    free = list(hidden)
    rng.shuffle(free)
    while free:
        kind = rng.choice(["oneof", "or", "unknown"], p=[0.5, 0.3, 0.2])
        if kind == "unknown":
            unknown.append(free.pop())
            continue
        size = int(rng.integers(1, min(3, len(free)) + 1))
        group = [free.pop() for _ in range(size)]
        if rng.random() < 0.3 and len(hidden) > size:  # reach into another group
            other = [h for h in hidden if h not in group]
            group.append(str(rng.choice(other)))
        lits = tuple(Lit(a, bool(rng.random() >= 0.2)) for a in group)
        if kind == "oneof" and len(lits) >= 2:
            oneof.append(lits)
        elif kind == "oneof":
            oneof.append((lits[0], Lit(lits[0].atom, not lits[0].positive)))
        else:
            disjunctions.append(lits)
    actions: list[Act] = []
    for i in range(int(rng.integers(2, 6))):
        effects = []
        for _ in range(int(rng.integers(1, 3))):
            target = atoms[int(rng.integers(len(atoms)))] if rng.random() < 0.25 else (
                visible[int(rng.integers(len(visible)))]
            )
            condition = _lits(rng, atoms, 1, 0.4) if rng.random() < 0.35 else ()
            effects.append(Effect(condition, Lit(target, bool(rng.random() >= 0.35))))
        actions.append(
            Act(f"a{i}", _lits(rng, atoms, int(rng.integers(0, 3)), 0.35), tuple(effects))
        )
    for i in range(int(rng.integers(1, 3))):
        observed = _lits(rng, hidden if rng.random() < 0.8 else atoms, 1, 0.0)
        effects = ()
        if rng.random() < 0.5:  # a sensing action with effects
            target = visible[int(rng.integers(len(visible)))]
            condition = _lits(rng, atoms, 1, 0.4) if rng.random() < 0.3 else ()
            effects = (Effect(condition, Lit(target, bool(rng.random() >= 0.3))),)
        actions.append(
            Act(
                f"s{i}",
                _lits(rng, visible, int(rng.integers(0, 2)), 0.3),
                effects,
                tuple(lit.atom for lit in observed),
            )
        )
    init = frozenset(v for v in visible if rng.random() < 0.5)
    goal = _lits(rng, visible if rng.random() < 0.6 else atoms, int(rng.integers(1, 3)), 0.3)
    return RandomProblem(
        seed,
        tuple(visible),
        tuple(hidden),
        init,
        tuple(oneof),
        tuple(disjunctions),
        tuple(unknown),
        tuple(actions),
        goal,
    )


class TooLarge(Exception):
    """More reachable beliefs than :data:`MAX_BELIEFS`."""


Belief = frozenset[frozenset[str]]


def _children(problem: RandomProblem, b: Belief) -> Iterator[list[Belief]]:
    """Yield, per action applicable in every state of ``b``, the beliefs it leads to."""
    for a in problem.actions:
        if not all(a.applies(s) for s in b):
            continue
        after = [a.apply(s) for s in b]
        if not a.observes:
            yield [frozenset(after)]
            continue
        parts: dict[tuple[bool, ...], set[frozenset[str]]] = {}
        for s in after:
            parts.setdefault(a.observe(s), set()).add(s)
        yield [frozenset(p) for p in parts.values()]


def brute_force(problem: RandomProblem, max_beliefs: int = MAX_BELIEFS) -> bool:
    """Return whether a conditional plan reaches the goal in every initial world.

    Raises:
        TooLarge: past ``max_beliefs`` reachable beliefs.
        ValueError: for a problem without an initial world.
    """
    worlds = problem.worlds()
    if not worlds:
        raise ValueError("no initial world")
    start: Belief = frozenset(worlds)
    edges: dict[Belief, list[list[Belief]]] = {}
    stack = [start]
    while stack:
        b = stack.pop()
        if b in edges:
            continue
        if len(edges) >= max_beliefs:
            raise TooLarge(f"over {max_beliefs} beliefs")
        edges[b] = list(_children(problem, b))
        stack.extend(c for children in edges[b] for c in children if c not in edges)
    good = {b for b in edges if all(problem.goal_holds(s) for s in b)}
    changed = True
    while changed:
        changed = False
        for b, options in edges.items():
            if b not in good and any(all(c in good for c in cs) for cs in options):
                good.add(b)
                changed = True
    return start in good


def world_has_plan(problem: RandomProblem, world: frozenset[str]) -> bool:
    """Return whether some action sequence leads ``world`` (fully known) to the goal."""
    seen = {world}
    layer = [world]
    while layer:
        if any(problem.goal_holds(s) for s in layer):
            return True
        nxt = []
        for s in layer:
            for a in problem.actions:
                if a.applies(s):
                    t = a.apply(s)
                    if t not in seen:
                        seen.add(t)
                        nxt.append(t)
        layer = nxt
    return False


def runs(problem: RandomProblem, plan) -> str | None:  # type: ignore[no-untyped-def]
    """Execute ``plan`` in every initial world; return the first failure, or None."""
    from planner import ActionNode, FailNode

    for world in problem.worlds():
        node, state, step = plan, world, 0
        while node is not None:
            if isinstance(node, FailNode):
                return f"world {sorted(world)}: a fail leaf"
            action = problem.action(node.action)
            if action is None:
                return f"step {step}: unknown action {node.action!r}"
            if not action.applies(state):
                return f"world {sorted(world)}, step {step}: {node.action} not applicable"
            state = action.apply(state)
            if isinstance(node, ActionNode):
                if not set(action.observes) <= problem.constants():
                    return f"step {step}: sensing action {node.action} without branches"
                node = node.next  # it senses only constants: an ordinary action
            else:
                if node.observes != action.observes:
                    return f"step {step}: {node.action} observes {node.observes}"
                found, node = node.branch(action.observe(state))
                if not found:
                    return f"world {sorted(world)}, step {step}: no branch"
            step += 1
        if not problem.goal_holds(state):
            return f"world {sorted(world)}: the goal does not hold at the end"
    return None


@dataclass(frozen=True, slots=True)
class Verdict:
    """The planner against brute force on one problem.

    Attributes:
        seed: the problem's seed.
        exists: brute force: a plan exists (``None``: too large, or no world).
        status: the planner's status (``solved``, ``unsolvable``, ``gave up``, ...).
        unsound: what contradicts brute force, if anything.
    """

    seed: int
    exists: bool | None
    status: str
    unsound: str | None


def check(seed: int, timeout: float = 20.0) -> Verdict:
    """Solve the problem of ``seed`` with the planner and check it against brute force.

    Even seeds are read from PDDL text, odd ones built with unified-planning.
    """
    import planner

    problem = generate(seed)
    try:
        exists: bool | None = brute_force(problem)
    except (TooLarge, ValueError):
        exists = None
    if seed % 2 == 0:
        up_problem = planner.read_problem_text(*problem.pddl())
    else:
        up_problem = problem.built()
    result = planner.solve(up_problem, engine="fast-downward", timeout=timeout)
    status = result.status.value
    if result.status is planner.Status.UNSOLVABLE and not result.proven:
        status = "gave up"
    unsound = None
    if result.status is planner.Status.SOLVED:
        failure = runs(problem, result.plan)
        report = planner.validate(result.task, result.plan)
        if failure is not None:
            unsound = f"invalid plan: {failure}"
        elif not report.valid:
            unsound = "the planner's validator rejects its own plan"
        elif exists is False:
            unsound = "solved where brute force finds no plan"
    elif result.proven:
        proof = result.proof
        assert proof is not None
        world = problem.init | frozenset(proof.world)
        if exists:
            unsound = f"proven unsolvable where a plan exists: {result.message}"
        elif world not in problem.worlds():
            unsound = f"the proof names no initial world: {sorted(world)}"
        elif world_has_plan(problem, world):
            unsound = f"the world the proof names has a plan: {sorted(world)}"
    elif result.status is planner.Status.ERROR and exists is not None:
        unsound = f"error on a problem with worlds: {result.message}"
    return Verdict(seed, exists, status, unsound)


def tally(verdicts: Iterable[Verdict]) -> dict[str, int]:
    """Count verdicts by (brute force, planner) outcome, and the unsound ones."""
    counts: dict[str, int] = {}
    for v in verdicts:
        truth = {True: "plan exists", False: "no plan", None: "not decided"}[v.exists]
        key = f"{truth} / {v.status}"
        counts[key] = counts.get(key, 0) + 1
        if v.unsound:
            counts["UNSOUND"] = counts.get("UNSOUND", 0) + 1
    return dict(sorted(counts.items()))


def main(argv: list[str] | None = None) -> None:
    """Print the tally of the planner against brute force over a range of seeds."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--count", type=int, default=2000)
    args = parser.parse_args(argv)
    start = time.monotonic()
    verdicts = [check(s) for s in range(args.first_seed, args.first_seed + args.count)]
    for key, n in tally(verdicts).items():
        print(f"{n:6d}  {key}")
    for v in verdicts:
        if v.unsound:
            print(f"seed {v.seed}: {v.unsound}")
    print(f"{len(verdicts)} problems in {time.monotonic() - start:.0f} s")


if __name__ == "__main__":
    main()
