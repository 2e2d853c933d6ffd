"""The outcomes and the bounds of a conditional search (:mod:`planner.search.conditional`)."""

from __future__ import annotations

from dataclasses import dataclass


class SearchFailed(Exception):
    """No plan was found for some belief (the search is incomplete: not a proof).

    Args:
        message: why.
        loop: whether the failure depends on the current path (a loop, or the depth bound),
            so the same belief reached by another path may still succeed.
    """

    def __init__(self, message: str, *, loop: bool = False) -> None:
        super().__init__(message)
        self.loop = loop


class SearchExhausted(SearchFailed):
    """Too many walks failed (``SearchLimits.max_failures``): the search gives up as a whole."""


class Unsolvable(Exception):
    """A world admits no classical plan at all, so no conditional plan exists."""


class SearchTimeout(Exception):
    """The time limit ran out."""


@dataclass(frozen=True, slots=True)
class SearchLimits:
    """Bounds and switches of one search.

    Attributes:
        deadline: wall-clock end (``time.monotonic()``).
        call_timeout: limit of one classical call, seconds.
        max_depth: longest plan path before a branch counts as looping.
        world_tries: sample worlds tried per belief before it fails.
        reuse_candidates: nodes with the same visible knowledge tried for reuse.
        lookahead: levels of open outcomes planned ahead in batches.
        frontier: open beliefs per look-ahead level, at most.
        max_failures: failed sample-world plans before the whole search gives up.
        guides: worlds planned for the largest open belief of a look-ahead batch (capped
            by the product size), the walk of each traced and the one that senses most kept.
        passing: sense, on the way, atoms that settle what the plan needs.
        serial: plan independent goal atoms one at a time (:mod:`planner.search.subgoals`).
        allow_fail: a belief whose states all admit no classical plan (proven by the
            engine) gets a fail leaf instead of making the problem unsolvable.
    """

    deadline: float
    call_timeout: float = 60.0
    max_depth: int = 2000
    world_tries: int = 3
    reuse_candidates: int = 6
    lookahead: int = 8
    frontier: int = 256
    max_failures: int = 100
    guides: int = 8
    passing: bool = True
    serial: bool = True
    allow_fail: bool = False
