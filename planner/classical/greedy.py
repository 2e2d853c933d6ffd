"""Greedy best-first search with the additive heuristic, for worlds too large to search blindly.

The breadth-first search of :mod:`planner.classical.in_process` settles a query when a world's
own state space is small. Some are not: a cloghuge world is five trucks, an airplane and five
packages, a product of independent parts that breadth-first search enumerates (hundreds of
thousands of states within a plan's length), while a greedy search guided by the additive
heuristic h_add (Bonet & Geffner's: the cost of a set of atoms is the sum of their costs in the
delete relaxation) delivers a package in tens to hundreds of expansions there. Its plans are
not shortest; the conditional search only needs one plan per sample world.

Every successor is estimated when it is generated (deferring the estimate to when a state is
taken costs fewer estimates, but stalls on cloghuge's plateaus). The search is complete on the
states it reaches and exact for the ground task: a state whose estimate is infinite (a goal
atom unreachable even in the relaxation, which ignores deletes and negative preconditions)
has no plan, so it is pruned, and an exhausted search proves the query unsolvable. Ties
between states of equal estimate go to the one generated first, and successors are generated
in a fixed order: the plan is the same on every run. It takes conjunctions of positive goal
atoms and tasks without conditional effects; anything else is left to the engine.
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Callable, Sequence

from planner import formula as fm
from planner.classical.engines import CallResult, CallStatus
from planner.classical.state_space import bits, plan_path
from planner.grounding.ground import GroundAction

#: States one query may expand here.
MAX_EXPANSIONS = 2_000
#: The deadline is read every this many expanded states.
CLOCK_EVERY = 64


class GreedySearch:
    """Greedy best-first search over the ordinary actions of a ground task.

    Args:
        actions: the task's ordinary (not sensing) actions.
        atoms: how many atoms the task has.
        candidates: the actions worth testing in a state (a superset of the applicable
            ones, in a fixed order).
        expansions: states one query may expand.
    """

    def __init__(
        self,
        actions: Sequence[GroundAction],
        atoms: int,
        candidates: Callable[[int], list[GroundAction]],
        expansions: int = MAX_EXPANSIONS,
    ) -> None:
        if expansions < 1:
            raise ValueError(f"a search budget is at least 1, got {expansions}")
        self.usable = not any(a.conditional for a in actions)
        self.candidates = candidates
        self.expansions = expansions
        self._atoms = atoms
        self._slot = {a.index: k for k, a in enumerate(actions)}
        self._needs: list[int] = []
        self._adds: list[tuple[int, ...]] = []
        self._by_atom: list[list[int]] = [[] for _ in range(atoms)]
        self._free: list[int] = []  # actions that need no atom
        for k, a in enumerate(actions):
            masks = fm.literal_masks(a.pre)
            pos = tuple(bits(masks[0])) if masks is not None else ()
            if masks is None:
                self.usable = False
            self._needs.append(len(pos))
            self._adds.append(tuple(bits(a.add)))
            for atom in pos:
                self._by_atom[atom].append(k)
            if not pos:
                self._free.append(k)

    def search(
        self, state: int, goal: tuple[int, ...], deadline: float
    ) -> CallResult:
        """Return a plan from ``state`` to a state holding every atom of ``goal``.

        Returns:
            SOLVED with the plan (action indices), UNSOLVABLE when every state the search
            can reach is exhausted, GAVE_UP past the budget, TIMEOUT past ``deadline``.
        """
        goal_mask = 0
        for g in goal:
            goal_mask |= 1 << g
        h = self.estimate(state, goal)
        if h is None:
            return CallResult(
                CallStatus.UNSOLVABLE,
                message="a goal atom is unreachable even with deletes ignored",
            )
        parent: dict[int, tuple[int, int] | None] = {state: None}
        queue: list[tuple[int, int, int]] = [(h, 0, state)]
        made = 0
        expanded = 0
        while queue:
            _, _, s = heapq.heappop(queue)
            if s & goal_mask == goal_mask:
                return CallResult(CallStatus.SOLVED, plan_path(parent, s))
            expanded += 1
            if expanded > self.expansions:
                return CallResult(CallStatus.GAVE_UP, message="over the greedy budget")
            if expanded % CLOCK_EVERY == 0 and time.monotonic() > deadline:
                return CallResult(CallStatus.TIMEOUT, message="time limit reached")
            for action in self.candidates(s):
                if not action.test(s):
                    continue
                after = action.apply(s)
                if after in parent:
                    continue
                parent[after] = (s, action.index)
                h = self.estimate(after, goal)
                if h is None:
                    continue  # no plan from there
                made += 1
                heapq.heappush(queue, (h, made, after))
        return CallResult(
            CallStatus.UNSOLVABLE,
            message="greedy search in this process exhausted the states from which "
            f"the goal is reachable with deletes ignored ({len(parent)} reached)",
        )

    def estimate(self, state: int, goal: tuple[int, ...]) -> int | None:
        """Return h_add of ``goal`` from ``state`` (None: a goal atom is unreachable).

        Unit action costs; an action's cost is one plus the sum of its precondition atoms'
        costs, an atom's the least over the actions adding it. Atoms are settled in order
        of cost (an action's cost exceeds each of its preconditions', so a bucket queue
        serves), until every goal atom is.
        """
        cost: list[int | None] = [None] * self._atoms
        settled = [False] * self._atoms
        wanted = set(goal)
        waiting = list(self._needs)
        spent = [0] * len(self._needs)
        buckets: list[list[int]] = [[]]
        rest = state
        while rest:
            low = rest & -rest
            rest ^= low
            atom = low.bit_length() - 1
            cost[atom] = 0
            buckets[0].append(atom)
        for k in self._free:
            for atom in self._adds[k]:
                if cost[atom] is None:
                    cost[atom] = 1
                    _put(buckets, 1, atom)
        unsettled = len(wanted)
        level = 0
        while level < len(buckets) and unsettled:
            for atom in buckets[level]:
                if settled[atom] or cost[atom] != level:
                    continue  # settled already, or queued again at a lower cost
                settled[atom] = True
                if atom in wanted:
                    unsettled -= 1
                for k in self._by_atom[atom]:
                    spent[k] += level
                    waiting[k] -= 1
                    if waiting[k]:
                        continue
                    c = spent[k] + 1
                    for added in self._adds[k]:
                        old = cost[added]
                        if old is None or c < old:
                            cost[added] = c
                            _put(buckets, c, added)
            level += 1
        total = 0
        for g in goal:
            reached = cost[g]
            if reached is None:
                return None
            total += reached
        return total


def _put(buckets: list[list[int]], level: int, atom: int) -> None:
    while len(buckets) <= level:
        buckets.append([])
    buckets[level].append(atom)
