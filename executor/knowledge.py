"""The knowledge base: what the executor knows of the planning state, and replanning.

It starts from the ground task of the problem (known true atoms, hidden atoms and
their ``oneof`` / ``unknown`` constraints), applies the effects of every action
carried out and records every observation. Before an action its precondition is
checked against what is known; after a failure, :meth:`KnowledgeBase.problem_text`
states a new problem from the current knowledge (the original goal, a new
``:init``), which the executor plans and runs.
"""

from __future__ import annotations

from collections.abc import Iterable

import planner
from executor.sensing import SensingAction, sensing_actions
from planner import sexpr

#: Replans a run may make before it gives up.
DEFAULT_MAX_REPLANS = 3


class KnowledgeError(ValueError):
    """An action or atom the problem does not have, or a contradiction."""


def replace_init(problem_text: str, items: Iterable[str]) -> str:
    """Return the problem text with its ``(:init ...)`` section replaced.

    The text is read and written by :mod:`planner.sexpr` (comments dropped,
    atoms lower-cased, as the planner reads them).

    Raises:
        KnowledgeError: If the text is malformed or the problem has no ``:init``
            section.

    >>> replace_init("(define (problem p) (:init (a)) (:goal (b)))", ["(c)", "(d)"])
    '(define (problem p) (:init (c) (d)) (:goal (b)))'
    """
    try:
        (problem,) = sexpr.parse_all(problem_text)
        init = [item for text in items for item in sexpr.parse_all(text)]
    except (sexpr.SExprError, ValueError) as error:
        raise KnowledgeError(f"cannot restate the problem: {error}") from None
    if not isinstance(problem, list):
        raise KnowledgeError("the problem text is not a (define ...) expression")
    for i, section in enumerate(problem):
        if isinstance(section, list) and section[:1] == [":init"]:
            return sexpr.to_text([*problem[:i], [":init", *init], *problem[i + 1 :]])
    raise KnowledgeError("the problem has no (:init ...) section")


class KnowledgeBase:
    """Known atoms of one problem, kept up to date during execution.

    Args:
        domain: Domain text.
        problem: Problem text.

    Raises:
        KnowledgeError: If the texts do not parse or ground.
    """

    def __init__(self, domain: str, problem: str) -> None:
        try:
            parsed = planner.read_problem_text(domain, problem)
            self.task = planner.ground(parsed)
        except (planner.PddlError, planner.GroundingError) as error:
            raise KnowledgeError(str(error)) from None
        self.domain = domain
        self.problem = problem
        self._actions = {a.label: a for a in self.task.actions}
        self._atoms = {self.task.atom_label(i): i for i in range(len(self.task.atoms))}
        self.true = self.task.init  # bits known true
        hidden = 0
        for i in self.task.hidden:
            hidden |= 1 << i
        self.unknown = hidden  # bits whose value is not known
        # How each known atom came to be known: "init" (given), "effect" (an
        # action carried out), "observed" (a skill sensed it) or "inferred"
        # (a oneof implied it).
        self.source: dict[int, str] = {
            i: "init"
            for i in range(len(self.task.atoms))
            if not hidden >> i & 1 and self.task.init >> i & 1
        }
        #: The domain's sensing actions, to sense an atom on any object the
        #: way the plan would (a candidate standing in for a symbol too).
        self.sensing: tuple[SensingAction, ...] = sensing_actions(
            domain, problem, ((a.name, a.args) for a in self.task.actions)
        )

    def _action(self, label: str):  # type: ignore[no-untyped-def]
        action = self._actions.get(label)
        if action is None:
            raise KnowledgeError(f"the problem has no action {label!r}")
        return action

    def holds(self, atom: str) -> bool | None:
        """Return True/False if ``atom`` is known, None if it is unknown.

        Raises:
            KnowledgeError: If the problem has no such atom.
        """
        index = self._atoms.get(atom)
        if index is None:
            raise KnowledgeError(f"the problem has no atom {atom!r}")
        if self.unknown >> index & 1:
            return None
        return bool(self.true >> index & 1)

    def check(self, label: str) -> str | None:
        """Return why ``label``'s precondition is not known to hold, or None.

        Unknown atoms count as false, so a precondition on something unobserved is
        reported rather than assumed.
        """
        action = self._action(label)
        if action.test(self.true & ~self.unknown):
            return None
        return f"the precondition of {label} is not known to hold"

    def apply(self, label: str) -> None:
        """Apply the effects of the action ``label``, carried out successfully."""
        action = self._action(label)
        before = self.true
        self.true = action.apply(self.true)
        # an atom the action set or cleared is known from now on
        changed = before ^ self.true | action.add | action.delete
        self.unknown &= ~changed
        for i in range(len(self.task.atoms)):
            if changed >> i & 1:
                self.source[i] = "effect"

    def adds(self, label: str) -> frozenset[str]:
        """Return the atoms the action ``label`` makes true (none for an unknown one)."""
        action = self._actions.get(label)
        if action is None:
            return frozenset()
        return frozenset(
            self.task.atom_label(i)
            for i in range(len(self.task.atoms))
            if action.add >> i & 1
        )

    def observe(self, atom: str, value: bool) -> None:
        """Record an observation of ``atom``, and what the ``oneof`` constraints imply.

        Raises:
            KnowledgeError: If the problem has no such atom, or the value contradicts
                what is known.
        """
        index = self._atoms.get(atom)
        if index is None:
            raise KnowledgeError(f"the problem has no atom {atom!r}")
        known = self.holds(atom)
        if known is not None and known != value:
            raise KnowledgeError(f"{atom} observed {value}, known {known}")
        self._set(index, value)
        self.source[index] = "observed"
        self._propagate()

    def sensing_actions(self, atom: str) -> tuple[str, ...]:
        """Return the labels of the problem's actions that observe ``atom``, sorted.

        Unknown atoms have none.
        """
        index = self._atoms.get(atom)
        return tuple(
            sorted(
                label
                for label, action in self._actions.items()
                if index is not None and index in action.observes
            )
        )

    def how_known(self, atom: str) -> str | None:
        """Return how ``atom`` came to be known (see ``source``), None if unknown."""
        index = self._atoms.get(atom)
        if index is None or self.unknown >> index & 1:
            return None
        return self.source.get(index, "init")

    def correct(self, atom: str, value: bool) -> None:
        """Replace what was believed of ``atom`` by what a skill observed.

        For an atom that was inferred or assumed: the observation overrides it,
        and every atom inferred from the same ``oneof`` is unknown again before
        the constraints are propagated anew.

        Raises:
            KnowledgeError: If the problem has no such atom, or the observation
                leaves a ``oneof`` with no literal that can hold: the
                observations contradict the problem (one of them is wrong, or
                the world is not as the problem states; the executor cannot
                tell which, so it says no more).
        """
        index = self._atoms.get(atom)
        if index is None:
            raise KnowledgeError(f"the problem has no atom {atom!r}")
        for group in self.task.oneof:
            if any(a == index for a, _ in group):
                for a, _ in group:
                    if self.source.get(a) == "inferred":
                        self.unknown |= 1 << a
                        self.source.pop(a, None)
        self._set(index, value)
        self.source[index] = "observed"
        for group in self.task.oneof:
            values = [self._literal(a, positive) for a, positive in group]
            if all(v is False for v in values):
                literals = " ".join(self._fact(a, p) for a, p in group)
                raise KnowledgeError(
                    f"{atom} observed {value}: no literal of (oneof {literals}) "
                    "can hold, so the observations contradict the problem"
                )
        self._propagate()

    def forget(self, atom: str) -> None:
        """Make an observed ``atom`` unknown again: what observed it no longer holds.

        Every atom inferred from a ``oneof`` it is in is unknown again too, and
        the constraints are propagated anew from what is still known. An atom
        that is not observed stays as it is.

        Raises:
            KnowledgeError: If the problem has no such atom.
        """
        index = self._atoms.get(atom)
        if index is None:
            raise KnowledgeError(f"the problem has no atom {atom!r}")
        if self.source.get(index) != "observed":
            return
        for group in self.task.oneof:
            if any(a == index for a, _ in group):
                for a, _ in group:
                    if self.source.get(a) == "inferred":
                        self.unknown |= 1 << a
                        self.source.pop(a, None)
        self.unknown |= 1 << index
        self.source.pop(index, None)
        self._propagate()

    def _set(self, index: int, value: bool) -> None:
        self.unknown &= ~(1 << index)
        if value:
            self.true |= 1 << index
        else:
            self.true &= ~(1 << index)

    def _propagate(self) -> None:
        # oneof: exactly one literal holds
        changed = True
        while changed:
            changed = False
            for group in self.task.oneof:
                values = [self._literal(a, positive) for a, positive in group]
                if any(v is True for v in values):
                    for (a, positive), v in zip(group, values, strict=True):
                        if v is None:
                            self._set(a, not positive)
                            self.source[a] = "inferred"
                            changed = True
                elif values.count(None) == 1:
                    a, positive = group[values.index(None)]
                    self._set(a, positive)
                    self.source[a] = "inferred"
                    changed = True

    def _literal(self, atom: int, positive: bool) -> bool | None:
        if self.unknown >> atom & 1:
            return None
        return bool(self.true >> atom & 1) == positive

    def _fact(self, index: int, positive: bool = True) -> str:
        name, args = self.task.atoms[index]
        atom = f"({' '.join((name, *args))})"
        return atom if positive else f"(not {atom})"

    def init_items(self) -> list[str]:
        """Return the ``:init`` of a problem stated from the current knowledge."""
        items = [f"({' '.join((n, *a))})" for n, a in sorted(self.task.static_true)]
        for i in range(len(self.task.atoms)):
            if not self.unknown >> i & 1 and self.true >> i & 1:
                items.append(self._fact(i))
        stated: set[int] = set()
        for group in self.task.oneof:
            open_ = [(a, p) for a, p in group if self._literal(a, p) is None]
            if len(open_) > 1 and not any(
                self._literal(a, p) is True for a, p in group
            ):
                items.append(
                    "(oneof " + " ".join(self._fact(a, p) for a, p in open_) + ")"
                )
                stated.update(a for a, _ in open_)
        for i in self.task.hidden:
            if self.unknown >> i & 1 and i not in stated:
                items.append(f"(unknown {self._fact(i)})")
        return items

    def problem_text(self) -> str:
        """Return the original problem restated from the current knowledge."""
        return replace_init(self.problem, self.init_items())
