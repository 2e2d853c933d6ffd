"""Hidden atoms defined by other hidden atoms: found in the constraints, kept out of factors.

wumpus states its stench and breeze as clauses: ``stench c`` holds exactly when a wumpus is
on one of c's neighbours, ``(or (not (stench c)) (wumpus-at n1) ... (wumpus-at nk))`` plus
``(or (stench c) (not (wumpus-at ni)))`` for each neighbour. Such an atom adds no world (its
value is a function of the others'), but its clauses link the cells it reads, and a cell
next to two diagonals links those: the whole board becomes one group of 6^k joint values.
Taken out of the constraints as a *definition*, the atom is computed instead of listed, and
the groups are what is really chosen independently (wumpus: one per diagonal, 6 values).

A definition says ``lit ↔ AND(¬l1, ..., ¬lk)`` for the clauses ``lit ∨ l1 ∨ ... ∨ lk`` and
``¬lit ∨ ¬li`` (each i), the only clauses that mention the atom. An atom is taken as defined
only when nothing can change the definition: no action writes it or what it reads, it is in
no ``oneof``, and it reads no defined atom (nor is read by one).

In a :class:`planner.belief.factored.Belief` such an atom is *lazy*: in no factor, settled into
the known part when it is constant over the factors it reads, put into a factor when something
reads it (:func:`planner.belief.factored.settle`, :func:`planner.belief.factored.materialize`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from planner.grounding.ground import GroundTask

Literal = tuple[int, bool]
Clause = tuple[Literal, ...]


@dataclass(frozen=True, slots=True)
class Definition:
    """An atom whose value is a disjunction of literals over other atoms.

    Attributes:
        atom: the defined atom.
        pos: atoms of the disjunction's positive literals (bit mask).
        neg: atoms of its negative literals (bit mask).
        negated: the atom is the disjunction's negation (``d ↔ ¬(l1 ∨ ... ∨ lk)``).

    >>> d = Definition(atom=3, pos=0b011, neg=0, negated=False)  # d3 <-> a0 or a1
    >>> d.value(0b010), d.value(0b100)
    (True, False)
    >>> d.complete(0b010)
    10
    """

    atom: int
    pos: int
    neg: int
    negated: bool

    def __post_init__(self) -> None:
        if not self.pos | self.neg:
            raise ValueError("a definition reads at least one atom")
        if (self.pos | self.neg) >> self.atom & 1:
            raise ValueError("a definition cannot read its own atom")

    @property
    def reads(self) -> int:
        """Return the atoms the definition reads (bit mask)."""
        return self.pos | self.neg

    def value(self, state: int) -> bool:
        """Return the atom's value in a state whose read atoms are set."""
        some = bool(state & self.pos) or bool(~state & self.neg)
        return some != self.negated

    def complete(self, state: int) -> int:
        """Return ``state`` with the atom's bit set to its value."""
        bit = 1 << self.atom
        return state | bit if self.value(state) else state & ~bit


@dataclass(frozen=True, slots=True)
class Definitions:
    """The defined atoms of a task (shared by every belief of it).

    Attributes:
        items: the definitions, by atom.
        mask: the defined atoms (bit mask).
        constant: a memo of which definitions are constant over which factors
            (:mod:`planner.belief.factored` fills it).
    """

    items: tuple[Definition, ...]
    mask: int = 0
    by_atom: dict[int, Definition] = field(
        default_factory=dict, compare=False, hash=False, repr=False
    )
    constant: dict[tuple, bool] = field(
        default_factory=dict, compare=False, hash=False, repr=False
    )

    def __post_init__(self) -> None:
        mask = 0
        for d in self.items:
            mask |= 1 << d.atom
        object.__setattr__(self, "mask", mask)
        self.by_atom.update((d.atom, d) for d in self.items)

    def complete(self, state: int, atoms: int = -1) -> int:
        """Return ``state`` with the defined atoms (of ``atoms``) set to their values."""
        for d in self.items:
            if atoms >> d.atom & 1:
                state = d.complete(state)
        return state


def find_definitions(
    task: GroundTask,
) -> tuple[Definitions, tuple[Clause, ...]]:
    """Return the task's defined atoms and the ``or`` constraints left once they are out.

    The order is deterministic (atoms by index); an atom whose clauses fit the pattern but
    that reads, or is read by, an atom already taken is left in the constraints.
    """
    written = 0
    for action in task.actions:
        written |= action.add | action.delete
        for _, c_add, c_del in action.conditional:
            written |= c_add | c_del
    in_oneof = 0
    for lits in task.oneof:
        for a, _ in lits:
            in_oneof |= 1 << a
    hidden = 0
    for a in task.hidden:
        hidden |= 1 << a
    by_atom: dict[int, list[int]] = {}
    for ci, lits in enumerate(task.disjunctions):
        for a in dict.fromkeys(a for a, _ in lits):
            by_atom.setdefault(a, []).append(ci)
    taken: list[Definition] = []
    defined = reads = 0
    for atom in task.hidden:
        bit = 1 << atom
        if bit & (written | in_oneof) or atom not in by_atom:
            continue
        found = _definition(atom, [task.disjunctions[ci] for ci in by_atom[atom]])
        if found is None:
            continue
        if found.reads & (written | defined | ~hidden) or bit & reads:
            continue
        taken.append(found)
        defined |= bit
        reads |= found.reads
    kept = tuple(
        lits for lits in task.disjunctions if not any(1 << a & defined for a, _ in lits)
    )
    return Definitions(tuple(taken)), kept


def _definition(atom: int, clauses: Sequence[Clause]) -> Definition | None:
    """Return the definition of ``atom`` if ``clauses`` (all that mention it) give one."""
    for long in clauses:
        own = [positive for a, positive in long if a == atom]
        others = [(a, p) for a, p in long if a != atom]
        if len(own) != 1 or not others or len(clauses) != len(others) + 1:
            continue
        lit = own[0]
        wanted = {frozenset(((atom, not lit), (a, not p))) for a, p in others}
        rest = {frozenset(c) for c in clauses if c is not long}
        if rest != wanted or len(wanted) != len(others):
            continue
        pos = neg = 0
        for a, p in others:
            if p:
                pos |= 1 << a
            else:
                neg |= 1 << a
        if pos & neg:
            return None
        # lit ∨ l1 ∨ ... ∨ lk and ¬lit ∨ ¬li: lit ↔ ¬(l1 ∨ ... ∨ lk).
        return Definition(atom, pos, neg, negated=lit)
    return None
