"""A cache of classical plan suffixes, found again by what they read.

A deterministic action sequence behaves the same from any state that agrees on the atoms the
sequence *reads before writing them* (preconditions, conditions of effects, and finally the
goal). Each suffix of every classical plan found is stored with the state it started from in
the world it was planned for and that read set; a suffix then serves any state ``s`` with
``(s ^ start) & reads == 0``, a single bit test, with no new classical call.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from planner import formula as fm
from planner.belief.factored import Belief
from planner.grounding.ground import GroundTask


@dataclass(frozen=True, slots=True)
class Suffix:
    """A plan suffix that reaches the cache's goal from ``start``, reading only ``reads`` first."""

    actions: tuple[int, ...]
    start: int
    reads: int


class SuffixCache:
    """Classical plan suffixes indexed by the visible (non-hidden) atoms they read.

    Suffixes are grouped by the mask ``R`` of visible atoms they read, and within a group by
    the values of those atoms at their start; a state is matched group by group on ``s & R``,
    then on the hidden atoms read.

    Args:
        task: the ground task.
        visible: bit mask of the atoms that are not hidden.
        per_key: how many suffixes to keep per group and start values (newest first).
        goal: the goal the plans reach (default: the task's).
    """

    def __init__(
        self,
        task: GroundTask,
        visible: int,
        per_key: int = 64,
        goal: fm.Formula | None = None,
    ) -> None:
        self.task = task
        self.visible = visible
        self.per_key = per_key
        self.groups: dict[int, dict[int, list[Suffix]]] = {}
        self._reads = [
            _mask(fm.atoms_of(a.pre))
            | _mask(a for cond, _, _ in a.conditional for a in fm.atoms_of(cond))
            for a in task.actions
        ]
        self._goal_reads = _mask(fm.atoms_of(task.goal if goal is None else goal))

    def add(self, state: int, plan: tuple[int, ...]) -> None:
        """Store every suffix of ``plan``, which reaches the cache's goal from ``state``."""
        acts = self.task.actions
        states = [state]
        writes = []
        for index in plan:
            action = acts[index]
            before = states[-1]
            states.append(action.apply(before))
            written = action.add | action.delete
            for test, (_, c_add, c_del) in zip(
                action.cond_tests, action.conditional, strict=True
            ):
                if test(before):
                    written |= c_add | c_del
            writes.append(written)
        reads = self._goal_reads
        for k in range(len(plan), -1, -1):
            if k < len(plan):
                reads = self._reads[plan[k]] | (reads & ~writes[k])
            seen = reads & self.visible
            bucket = self.groups.setdefault(seen, {}).setdefault(states[k] & seen, [])
            if not any(
                x.actions == plan[k:] and not (x.start ^ states[k]) & reads
                for x in bucket
            ):
                bucket.insert(0, Suffix(plan[k:], states[k], reads))
                del bucket[self.per_key :]

    def find(self, belief: Belief, limit: int) -> list[tuple[int, Suffix]]:
        """Return up to ``limit`` (state, suffix) pairs, one per suffix, serving ``belief``.

        The belief's states are never listed: a suffix serves it when some state agrees with
        the suffix's start on what it reads (:meth:`planner.belief.factored.Belief.matching`).
        """
        found: list[tuple[int, Suffix]] = []
        used: set[tuple[int, ...]] = set()
        shown, free = belief.known & self.visible, belief.free
        for seen, index in self.groups.items():
            if seen & free:
                firm = seen & ~free
                buckets = [b for key, b in index.items() if not (key ^ shown) & firm]
            else:
                buckets = [index.get(shown & seen, [])]
            for bucket in buckets:
                for suffix in bucket:
                    if suffix.actions in used:
                        continue
                    state = belief.matching(suffix.start, suffix.reads)
                    if state is None:
                        continue
                    found.append((state, suffix))
                    used.add(suffix.actions)
                    if len(found) >= limit:
                        return found
        return found


def _mask(atoms: Iterable[int]) -> int:
    m = 0
    for a in atoms:
        m |= 1 << a
    return m
