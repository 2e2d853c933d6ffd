"""Goals that can be planned one at a time: independent goal atoms.

A per-branch replanner follows a classical plan for one sample world, and that plan reaches
*all* the goal atoms at once: in colorballs it collects every ball on one tour, so the walk
senses every ball's cell and colour along the way, and the beliefs after the first delivery
differ by what was learnt about the others. None of them is shared, and the conditional plan
grows with the product of the balls' positions (colorballs-04-3: 38 059 nodes).

When the goal is a conjunction of positive atoms that depend on disjoint groups of hidden
atoms (the hidden atoms *relevant* to one goal atom, closed under the constraints that link
hidden atoms, share nothing with another's, and each goal atom has some), the goal atoms are
planned in goal order, one at a time: a walk's classical plan reaches the next goal atom not
yet known together with those before it (known where it is the next), the walk senses only
what that plan needs, and the belief where they are all known is planned anew for the rest.
What the walk learns is then about the current goal atom only, so the sub-plans for the
remaining ones are shared between all the branches that reach the same state (colorballs:
one per garbage cell and ball; clog: once a package is delivered, its truck and the airplane
stand where they do in every branch). A goal atom that an action can undo (clog: a delivered
package loaded again) is in every later plan's goal, so a plan that undoes it puts it back.

:func:`serial_goals` finds such goal atoms; :class:`Targets` says which goal the walks of
each belief plan for, and where planning them one at a time failed.

An atom is relevant to a goal atom when some action that adds or deletes an atom relevant
to it reads it (precondition, condition of an effect), or when a sensing action that
observes a relevant atom reads it; the goal atom is relevant to itself.
"""

from __future__ import annotations

from planner import formula as fm
from planner.belief.factored import Belief, known_true_mask
from planner.grounding.ground import GroundTask


def serial_goals(task: GroundTask) -> tuple[int, ...] | None:
    """Return the goal atoms to plan one at a time, in goal order, or ``None``.

    ``None`` unless the goal is a conjunction of at least two positive atoms, each with
    relevant hidden atoms (see the module docstring), and those of two goal atoms in
    disjoint groups (a goal atom that no hidden atom bears on gains nothing from being
    planned alone: the library's 40 books keep their one classical plan).
    """
    atoms = _positive_conjuncts(task.goal)
    if atoms is None or len(atoms) < 2:
        return None
    group = _hidden_groups(task)
    used: set[int] = set()
    for g in atoms:
        mine = {group[h] for h in _relevant_hidden(task, g)}
        if not mine or mine & used:
            return None  # nothing to sense for it, or sensed together with another
        used |= mine
    return atoms


class Targets:
    """The goal the walks of each belief plan for: the next serial goal atom, or the goal.

    Args:
        task: the ground task.
        serial: plan independent goal atoms one at a time when the task has them
            (:func:`serial_goals`); False: every walk plans for the whole goal.
    """

    def __init__(self, task: GroundTask, serial: bool) -> None:
        self.atoms = serial_goals(task) if serial else None
        # Beliefs where planning one goal atom at a time failed: the whole goal there.
        self.whole: set[Belief] = set()

    def of(self, b: Belief) -> int | None:
        """Return the goal atom the walks of ``b`` plan for, ``None`` for the whole goal.

        With independent goal atoms, the first one not known in ``b``, while another one
        is not known either.
        """
        if self.atoms is None or b in self.whole:
            return None
        true = known_true_mask(b)
        pending = [g for g in self.atoms if not true >> g & 1]
        return pending[0] if len(pending) > 1 else None

    def goal(self, target: int) -> fm.Formula:
        """Return what the walks for ``target`` plan to reach: it and the goal atoms before.

        The goal atoms before it are known where it is the target; planned for with it, a
        plan that undoes one (a package loaded again) also puts it back.
        """
        assert self.atoms is not None
        upto = self.atoms[: self.atoms.index(target) + 1]
        return fm.conjoin(fm.atom(g) for g in upto)

    def plan_whole(self, b: Belief) -> None:
        """Plan ``b`` for the whole goal from now on (one goal atom at a time failed)."""
        self.whole.add(b)


def _positive_conjuncts(goal: fm.Formula) -> tuple[int, ...] | None:
    """Return the atoms of a conjunction of positive atoms (or one atom), else ``None``.

    >>> _positive_conjuncts(("and", (("atom", 3), ("atom", 1))))
    (3, 1)
    >>> _positive_conjuncts(("and", (("atom", 3), ("not", ("atom", 1))))) is None
    True
    """
    parts = goal[1] if goal[0] == "and" else (goal,)
    if any(p[0] != "atom" for p in parts):
        return None
    return tuple(p[1] for p in parts)


def _relevant_hidden(task: GroundTask, goal_atom: int) -> set[int]:
    """Return the hidden atoms relevant to ``goal_atom`` (see the module docstring)."""
    reads = []
    for a in task.actions:
        read = _mask(fm.atoms_of(a.pre))
        changes = a.add | a.delete
        for cond, c_add, c_del in a.conditional:
            read |= _mask(fm.atoms_of(cond))
            changes |= c_add | c_del
        reads.append((changes | _mask(a.observes), read))
    relevant = 1 << goal_atom
    grown = True
    while grown:
        grown = False
        for touches, read in reads:
            if touches & relevant and read & ~relevant:
                relevant |= read
                grown = True
    return {h for h in task.hidden if relevant >> h & 1}


def _hidden_groups(task: GroundTask) -> dict[int, int]:
    """Return, for each hidden atom, a representative of its group of linked atoms."""
    parent = {a: a for a in task.hidden}

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for lits in (*task.oneof, *task.disjunctions):
        atoms = [a for a, _ in lits if a in parent]
        for a in atoms[1:]:
            parent[find(a)] = find(atoms[0])
    return {a: find(a) for a in task.hidden}


def _mask(atoms) -> int:  # type: ignore[no-untyped-def]
    m = 0
    for a in atoms:
        m |= 1 << a
    return m
