"""Plans for sample worlds: cached suffixes first, then classical calls batched ahead.

The conditional search (:mod:`planner.search.conditional`) walks, in a belief, the classical
plan of one of its states, a *sample world*. :class:`Guides` gives those plans for a belief:
the one a look-ahead chose for it, then cached plans (or suffixes) that reach the goal from
one of its states (:class:`planner.search.plan_cache.SuffixCache`, one per target of
:class:`planner.search.subgoals.Targets`), then the engine's plans for its first and last
states. Calls are batched level by level: :meth:`Guides.prefetch` plans, in one call, for
the other outcomes a walk leaves open, traces their walks (without solving anything) to find
the outcomes *they* will leave open, and so on for ``limits.lookahead`` levels, so one product
problem (:mod:`planner.classical.product`) plans a whole level of the AND/OR tree. With
``allow_fail``, the states the engine proves to have no plan are remembered as dead.
"""

from __future__ import annotations

import itertools
import time
from typing import Protocol

from planner.belief.factored import Belief
from planner.classical.engines import CallResult, CallStatus, ClassicalEngine, Query
from planner.classical.state_space import written_atoms
from planner.grounding.ground import GroundTask
from planner.plan import Plan
from planner.search.limits import (
    SearchFailed,
    SearchLimits,
    SearchTimeout,
    Unsolvable,
    UnsolvableProof,
)
from planner.search.plan_cache import SuffixCache
from planner.search.subgoals import Targets


class Walks(Protocol):
    """What the guides need of the conditional search that walks them."""

    initial: Belief | None

    def lookup(self, b: Belief) -> tuple[bool, Plan]:
        """Return a node built before that is valid for ``b``, if any."""
        ...

    def trace(
        self, belief: Belief, world: int, guide: tuple[int, ...], depth: int
    ) -> tuple[list, tuple]:
        """Walk ``guide`` in ``belief``, leaving the other outcomes of sensing unsolved."""
        ...


class Guides:
    """The classical plans the walks of each belief follow (see the module docstring).

    Args:
        task: the ground task.
        classical: the classical engine.
        limits: time and size bounds.
        targets: the goal each belief's walks plan for.
        visible: the atoms that are not hidden (bit mask).
        walks: the search that walks the plans.
    """

    def __init__(
        self,
        task: GroundTask,
        classical: ClassicalEngine,
        limits: SearchLimits,
        targets: Targets,
        visible: int,
        walks: Walks,
    ) -> None:
        self.task = task
        self.classical = classical
        self.limits = limits
        self.targets = targets
        self.visible = visible
        self.walks = walks
        # The guide a look-ahead chose for a belief: the plan whose walk senses the most.
        self.preferred: dict[Belief, tuple[int, tuple[int, ...]]] = {}
        # States proven to admit no plan (allow_fail), with what proved it.
        self.dead: dict[int, str] = {}
        # The suffixes of the plans that reach each target (None: the whole goal).
        self.caches: dict[int | None, SuffixCache] = {None: SuffixCache(task, visible)}
        self.unwritten = ~written_atoms(task.actions)

    def of(self, belief: Belief):  # type: ignore[no-untyped-def]
        """Yield (world, classical plan) pairs for ``belief``: cached ones first, then calls."""
        target = self.targets.of(belief)
        cache = self.cache(target)
        preferred = self.preferred.pop(belief, None)
        if preferred is not None:
            yield preferred
        for world, suffix in cache.find(belief, self.limits.world_tries):
            if preferred is None or suffix.actions != preferred[1]:
                yield world, suffix.actions
        picks = _ends(belief)
        results = self.call([self._query(w, target, belief) for w in picks])
        for world, result in zip(picks, results, strict=True):
            if result.status is CallStatus.SOLVED:
                cache.add(world, result.plan)
            elif result.status is CallStatus.UNSOLVABLE and self.limits.allow_fail:
                self.dead[world] = result.message
            elif (
                result.status is CallStatus.UNSOLVABLE
                and self.walks.initial is not None
                and world in self.walks.initial
            ):
                raise Unsolvable(
                    UnsolvableProof.of_world(self.task, world, target, result.message)
                )
            elif result.status is CallStatus.TIMEOUT:
                raise SearchTimeout(result.message)
            elif result.status is CallStatus.ERROR:
                raise SearchFailed(f"classical engine error: {result.message}")
        solved = [
            (w, r.plan)
            for w, r in zip(picks, results, strict=True)
            if r.status is CallStatus.SOLVED
        ]
        yield from solved
        if self.limits.allow_fail and not solved:
            yield from self._live_guides(belief)

    def _live_guides(self, belief: Belief):  # type: ignore[no-untyped-def]
        """Plan, in one batch, every state of ``belief`` not known to be dead (allow_fail)."""
        rest = self._live(belief, self.limits.frontier)
        if not rest:
            return
        target = self.targets.of(belief)
        results = self.call([self._query(w, target, belief) for w in rest])
        for world, result in zip(rest, results, strict=True):
            if result.status is CallStatus.SOLVED:
                self.cache(target).add(world, result.plan)
                yield world, result.plan
            elif result.status is CallStatus.UNSOLVABLE:
                self.dead[world] = result.message

    def prefetch(self, beliefs: list[Belief]) -> None:
        """Plan, in batched calls, for beliefs the search will solve next.

        ``beliefs`` are the other outcomes of a walk. Those no memo or cached plan covers get a
        plan for one of their worlds; then each one's own walk is traced (without solving
        anything) to find the outcomes *it* will leave open, and so on for ``limits.lookahead``
        levels: one product call (:mod:`planner.classical.product`) plans a whole level of the
        AND/OR tree instead of one call per leaf.
        """
        frontier = beliefs
        for level in range(self.limits.lookahead + 1):
            need: list[Belief] = []
            guided: list[tuple[Belief, int, tuple[int, ...]]] = []
            for b in frontier:
                known_node, _ = self.walks.lookup(b)
                if known_node:
                    continue
                hits = self.cache(self.targets.of(b)).find(b, 1)
                if hits:
                    world, suffix = hits[0]
                    guided.append((b, world, suffix.actions))
                else:
                    need.append(b)
            if need:
                # Both ends of each belief, as :meth:`of` picks them (in a chain of single
                # outcomes the other end's plan serves a later belief), and more worlds
                # of the largest one while products make them cheap: the walk of each
                # is traced and the one that senses the most guides the belief.
                k = min(self.limits.guides, getattr(self.classical, "product", 1))
                largest = max(need, key=lambda b: b.count)
                picks = [
                    (b, w)
                    for b in need
                    for w in (_candidates(b, k) if b is largest else _ends(b))
                ]
                targets = {b: self.targets.of(b) for b in need}
                results = self.call([self._query(w, targets[b], b) for b, w in picks])
                allow_fail = self.limits.allow_fail
                found: dict[Belief, list[tuple[int, tuple[int, ...]]]] = {}
                for (b, world), result in zip(picks, results, strict=True):
                    if result.status is CallStatus.UNSOLVABLE and allow_fail:
                        self.dead[world] = result.message
                    if result.status is not CallStatus.SOLVED:
                        continue
                    self.cache(targets[b]).add(world, result.plan)
                    found.setdefault(b, []).append((world, result.plan))
                guided.extend(
                    (b, *pair) for b, pairs in found.items() for pair in pairs
                )
            if level == self.limits.lookahead:
                return
            frontier = []
            best: dict[Belief, tuple[int, list]] = {}
            for b, world, guide in guided:
                try:
                    steps, end = self.walks.trace(b, world, guide, 0)
                except SearchFailed:
                    continue
                opened = [p for _, _, o, _ in steps if o for p in o.values()]
                if end[0] == "open":
                    opened.append(end[1])
                if b not in best or len(opened) > best[b][0]:
                    best[b] = (len(opened), opened)
                    self.preferred[b] = (world, guide)
            for _, opened in best.values():
                frontier.extend(opened)
                if len(frontier) > self.limits.frontier:
                    return  # the tree fans out: plan it level by level later
            if not frontier:
                return

    def call(self, queries: list[Query]) -> list[CallResult]:
        """Return the classical engine's answers to ``queries``, within the time left."""
        remaining = self.limits.deadline - time.monotonic()
        if remaining <= 0:
            raise SearchTimeout("time limit reached")
        return self.classical.solve(queries, min(self.limits.call_timeout, remaining))

    def all_dead(self, b: Belief) -> bool:
        """Return whether every state of ``b`` is known to admit no plan (allow_fail)."""
        if b.count > len(self.dead):
            return False
        return all(s in self.dead for s in b)

    def _live(self, b: Belief, n: int) -> list[int]:
        """Return up to ``n`` states of ``b`` not known to be dead, in the belief's order."""
        return list(itertools.islice((s for s in b if s not in self.dead), n))

    def cache(self, target: int | None) -> SuffixCache:
        """Return the suffixes of the plans that reach ``target`` (or the goal)."""
        cache = self.caches.get(target)
        if cache is None:
            assert target is not None  # the whole goal's cache is built with the guides
            cache = self.caches[target] = SuffixCache(
                self.task, self.visible, goal=self.targets.goal(target)
            )
        return cache

    def _query(self, world: int, target: int | None, b: Belief) -> Query:
        """Return the classical query for ``world`` of ``b``, planning for ``target``.

        Its ``avoid`` hint names the atoms uncertain in ``b`` that no action changes: among
        shortest plans, the in-process search prefers one whose steps the belief knows to
        apply (wumpus: along cells known safe, to the one uncertain cell next to the gold,
        rather than through the diagonals of uncertain cells).
        """
        goal = None if target is None else self.targets.goal(target)
        return Query(world, goal, b.free & self.unwritten)


def _ends(belief: Belief) -> list[int]:
    """Return the first and the last state of ``belief`` (one if it has one)."""
    low, high = belief.first(), belief.last()
    return [low] if low == high else [low, high]


def _candidates(belief: Belief, k: int) -> list[int]:
    """Return both ends of ``belief`` and, for a larger one, ``k`` states spread over it."""
    ends = _ends(belief)
    if belief.count <= 2 * k:
        return ends
    return ends + [w for w in belief.spread(k) if w not in ends][: k - 2]
