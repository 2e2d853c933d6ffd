"""The initial worlds of a ground task: constraint-linked groups of hidden atoms.

Hidden atoms linked by a ``oneof`` or ``or`` constraint form a group; the initial worlds are the
cartesian product of the groups' admissible assignments, so they are counted, sampled and
(when few) listed without ever listing the product. Hidden atoms the constraints define as a
function of others (:mod:`planner.belief.derived`) are in no group: each world computes them. The
groups are also the initial factors of a :class:`planner.belief.factored.Belief`. States are ``int``
bit sets over the atoms of a :class:`GroundTask`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

from planner.belief.derived import Definitions, find_definitions
from planner.grounding.ground import GroundTask

if TYPE_CHECKING:  # numpy is imported by whoever makes the generator, not here
    import numpy as np


class TooManyWorlds(ValueError):
    """More worlds than may be listed (one group of linked hidden atoms, or a whole list)."""

    def __init__(self, limit: int) -> None:
        super().__init__(f"more than {limit} initial worlds")
        self.limit = limit


#: No group of linked hidden atoms is listed beyond this many assignments.
GROUP_LIMIT = 1 << 17


def world_components(task: GroundTask, limit: int = GROUP_LIMIT) -> list[list[int]]:
    """Return, per group of hidden atoms linked by constraints, its admissible bit masks.

    The initial worlds are the cartesian product of these groups (each world ORs one mask
    of every group onto ``task.init``, then sets the defined atoms of
    :mod:`planner.belief.derived`), so their number is the product of the group sizes and a
    uniform sample draws one mask per group uniformly.
    """
    return world_structure(task, limit)[0]


def world_structure(
    task: GroundTask, limit: int = GROUP_LIMIT
) -> tuple[list[list[int]], Definitions]:
    """Return :func:`world_components` and the defined atoms kept out of them.

    Raises:
        TooManyWorlds: if one group alone has more than ``limit`` assignments.
    """
    definitions, disjunctions = find_definitions(task)
    hidden = [a for a in task.hidden if not definitions.mask >> a & 1]
    parent = {a: a for a in hidden}

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    constraints = [("oneof", c) for c in task.oneof] + [("or", c) for c in disjunctions]
    for _, lits in constraints:
        atoms = [a for a, _ in lits]
        for a in atoms[1:]:
            parent[find(a)] = find(atoms[0])
    groups: dict[int, list[int]] = {}
    for a in hidden:
        groups.setdefault(find(a), []).append(a)
    by_group: dict[int, list[tuple[str, tuple[tuple[int, bool], ...]]]] = {}
    for kind, lits in constraints:
        by_group.setdefault(find(lits[0][0]), []).append((kind, lits))
    groups_masks = [
        _solve_group(atoms, by_group.get(root, []), limit)
        for root, atoms in groups.items()
    ]
    return groups_masks, definitions


def _solve_group(
    atoms: list[int], cons: list[tuple[str, tuple[tuple[int, bool], ...]]], limit: int
) -> list[int]:
    """List the masks of ``atoms`` satisfying ``cons`` by backtracking with early pruning.

    Raises:
        TooManyWorlds: past ``limit`` masks (the group alone has more worlds than that).
    """
    atoms = _closing_order(atoms, cons)
    position = {a: i for i, a in enumerate(atoms)}
    touching: list[list[int]] = [[] for _ in atoms]
    closing: list[list[int]] = [[] for _ in atoms]
    for ci, (_, lits) in enumerate(cons):
        for a in dict.fromkeys(a for a, _ in lits):  # oneof(p, not p) names p twice
            touching[position[a]].append(ci)
        closing[max(position[a] for a, _ in lits)].append(ci)
    hits = [0] * len(cons)
    masks: list[int] = []

    budget = [
        4 * limit
    ]  # partial assignments tried: bounds the time as well as the count

    def rec(i: int, mask: int) -> None:
        budget[0] -= 1
        if budget[0] < 0:
            raise TooManyWorlds(limit)
        if i == len(atoms):
            masks.append(mask)
            if len(masks) > limit:
                raise TooManyWorlds(limit)
            return
        for value in (False, True):
            ok = True
            changed = []
            for ci in touching[i]:
                kind, lits = cons[ci]
                if any(a == atoms[i] and value == positive for a, positive in lits):
                    hits[ci] += 1
                    changed.append(ci)
                    if kind == "oneof" and hits[ci] > 1:
                        ok = False
            if ok:
                ok = all(hits[ci] >= 1 for ci in closing[i])
            if ok:
                rec(i + 1, mask | (1 << atoms[i]) if value else mask)
            for ci in changed:
                hits[ci] -= 1

    rec(0, 0)
    return masks


def _closing_order(
    atoms: list[int], cons: list[tuple[str, tuple[tuple[int, bool], ...]]]
) -> list[int]:
    """Order ``atoms`` so that constraints close (all their atoms assigned) early.

    The backtracking prunes a partial assignment only when a constraint closes; taking next
    the constraint with the fewest atoms still unplaced keeps each clause's atoms together
    (wumpus: thousands of times fewer partial assignments than the declaration order).
    """
    placed: dict[int, None] = {}
    pending = [dict.fromkeys(a for a, _ in lits) for _, lits in cons]
    while pending:
        best = min(
            range(len(pending)),
            key=lambda i: (sum(a not in placed for a in pending[i]), i),
        )
        for a in pending.pop(best):
            placed.setdefault(a, None)
    return list(placed) + [a for a in atoms if a not in placed]


def count_worlds(task: GroundTask, limit: int = GROUP_LIMIT) -> int:
    """Return the number of initial worlds (without listing them).

    Raises:
        TooManyWorlds: if one group of linked hidden atoms alone has more than ``limit``.
    """
    return math.prod(len(masks) for masks in world_components(task, limit))


def iter_worlds(task: GroundTask) -> Iterator[int]:
    """Yield every initial state consistent with the ``oneof`` and ``or`` constraints.

    Hidden atoms in no constraint take both values. The order is deterministic.
    """
    components, definitions = world_structure(task)
    for choice in itertools.product(*components):
        yield definitions.complete(task.init | sum(choice))


def sample_worlds(task: GroundTask, n: int, rng: np.random.Generator) -> list[int]:
    """Draw ``n`` initial worlds uniformly at random (with replacement)."""
    components, definitions = world_structure(task)
    picks = [rng.integers(0, len(masks), size=n) for masks in components]
    return [
        definitions.complete(
            task.init
            | sum(masks[int(p[i])] for masks, p in zip(components, picks, strict=True))
        )
        for i in range(n)
    ]


def initial_worlds(task: GroundTask, limit: int | None = None) -> list[int]:
    """Return the initial worlds as a list of states.

    Args:
        task: the ground task.
        limit: refuse beyond this many worlds.

    Raises:
        TooManyWorlds: if there are more than ``limit`` worlds.
        ValueError: if the constraints admit no world at all.
    """
    if limit is not None and count_worlds(task) > limit:
        raise TooManyWorlds(limit)
    worlds = list(iter_worlds(task))
    if not worlds:
        raise ValueError("the initial constraints admit no world")
    return worlds
