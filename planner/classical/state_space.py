"""The shared pieces of the in-process searches over a world's states.

Which actions to test in a state (each keyed on one atom its precondition needs, so a state
tests only those keyed on its true atoms), the atoms actions write, and a plan read back from
a search's parent links.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from planner import formula as fm
from planner.grounding.ground import GroundAction


def key_actions(
    actions: list[GroundAction], changing: int = 0
) -> tuple[list[GroundAction], dict[int, list[GroundAction]]]:
    """Key each action on one atom its precondition needs true, the rarest one.

    An expanded state then tests only the actions keyed on its true atoms (a doors move
    is keyed on the robot's cell), plus those whose precondition needs no atom true.
    Atoms of ``changing`` (those some action writes) come first: a wumpus move needs the
    robot's cell and the next cell's safety, as rare as each other, but the robot is in
    one cell while most cells are safe.

    Returns:
        The actions tested in every state, and atom -> the actions keyed on it (both
        in index order).

    >>> from planner.grounding.ground import GroundAction
    >>> a = GroundAction("a", (), ("atom", 0), 0, 0, (), (), 0)
    >>> b = GroundAction("b", (), ("and", (("atom", 0), ("atom", 1))), 0, 0, (), (), 1)
    >>> always, by_atom = key_actions([a, b])
    >>> always, sorted((k, [x.name for x in v]) for k, v in by_atom.items())
    ([], [(0, ['a']), (1, ['b'])])
    """
    needs: list[list[int]] = []
    uses: dict[int, int] = {}
    for action in actions:
        masks = fm.literal_masks(action.pre)
        atoms = [] if masks is None else bits(masks[0])
        needs.append(atoms)
        for atom in atoms:
            uses[atom] = uses.get(atom, 0) + 1
    always: list[GroundAction] = []
    by_atom: dict[int, list[GroundAction]] = {}
    for action, atoms in zip(actions, needs, strict=True):
        if not atoms:
            always.append(action)
            continue
        key = min(atoms, key=lambda a: (not changing >> a & 1, uses[a], a))
        by_atom.setdefault(key, []).append(action)
    return always, by_atom



def keyed(
    true: int,
    always: Sequence[GroundAction],
    by_atom: Mapping[int, Sequence[GroundAction]],
) -> list[GroundAction]:
    """Return the unkeyed actions and those keyed on an atom of ``true``, lowest atom first.

    Only these can apply in a state (or be known to apply in a belief) whose true atoms
    are ``true`` (see :func:`key_actions`).
    """
    found = list(always)
    rest = true
    while rest:
        low = rest & -rest
        rest ^= low
        actions = by_atom.get(low.bit_length() - 1)
        if actions is not None:
            found.extend(actions)
    return found


def written_atoms(actions: Sequence[GroundAction]) -> int:
    """Return the atoms some action adds or deletes (conditional effects included)."""
    m = 0
    for a in actions:
        m |= a.add | a.delete
        for _, c_add, c_del in a.conditional:
            m |= c_add | c_del
    return m


def bits(mask: int) -> list[int]:
    """Return the indices of the set bits of ``mask``, lowest first.

    >>> bits(0b10110)
    [1, 2, 4]
    """
    found: list[int] = []
    while mask:  # one step per set bit (a shift per index is quadratic in the atoms)
        low = mask & -mask
        found.append(low.bit_length() - 1)
        mask ^= low
    return found


def plan_path(
    parent: Mapping[int, tuple[int, int] | None], state: int
) -> tuple[int, ...]:
    """Return the actions that lead to ``state``, read back from a search's parent links.

    >>> plan_path({5: None, 6: (5, 0), 9: (6, 2)}, 9)
    (0, 2)
    """
    steps: list[int] = []
    link = parent[state]
    while link is not None:
        state, index = link
        steps.append(index)
        link = parent[state]
    return tuple(reversed(steps))
