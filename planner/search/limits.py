"""The outcomes and the bounds of a conditional search (:mod:`planner.search.conditional`)."""

from __future__ import annotations

from dataclasses import dataclass

from planner.grounding.ground import GroundTask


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


@dataclass(frozen=True, slots=True)
class UnsolvableProof:
    """Why no conditional plan exists: an initial world that admits no plan at all.

    A conditional plan carried out in one initial world is a sequence of actions. So when
    the *relaxation* of that world alone, fully known (a classical problem: its initial
    state, the task's actions, a sensing action for its effects, and a goal the task's goal
    implies), has no plan, no conditional plan exists. ``by`` names the complete search that
    exhausted it.

    Attributes:
        world: the hidden atoms true in that initial world (the others are false).
        relaxation: the classical problem shown to have no plan.
        by: what showed it.

    Raises:
        ValueError: for an empty ``relaxation`` or ``by``.
    """

    world: tuple[str, ...]
    relaxation: str
    by: str

    def __post_init__(self) -> None:
        if not self.relaxation or not self.by:
            raise ValueError("a proof names its relaxation and what showed it")

    @classmethod
    def of_world(
        cls, task: GroundTask, world: int, target: int | None, by: str
    ) -> UnsolvableProof:
        """Return the proof that initial state ``world`` of ``task`` admits no plan.

        Args:
            task: the ground task.
            world: the initial world's state.
            target: the goal atom the classical query asked for (one the goal needs), or
                ``None`` for the whole goal.
            by: what showed the query unsolvable (the classical result's message).
        """
        hidden = tuple(sorted(task.atom_label(a) for a in task.hidden if world >> a & 1))
        goal = (
            "the goal"
            if target is None
            else f"the goal atom ({task.atom_label(target)}) the goal needs"
        )
        return cls(
            world=hidden,
            relaxation=(
                "that world alone, fully known, with every action (a sensing action for "
                f"its effects), has no plan that reaches {goal}"
            ),
            by=by or "the classical engine proved it",
        )

    def __str__(self) -> str:
        """Return the proof in one line (the CLI's message)."""
        world = (
            ", ".join(self.world) + " hold (every other hidden atom false)"
            if self.world
            else "no hidden atom holds"
        )
        return f"in the initial world where {world}, {self.relaxation}: {self.by}"


class Unsolvable(Exception):
    """An initial world admits no plan at all, so no conditional plan exists.

    Args:
        proof: the world and the relaxation shown to have no plan.
    """

    def __init__(self, proof: UnsolvableProof) -> None:
        super().__init__(str(proof))
        self.proof = proof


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
    max_depth: int = 100_000
    world_tries: int = 3
    reuse_candidates: int = 6
    lookahead: int = 8
    frontier: int = 256
    max_failures: int = 100
    guides: int = 8
    passing: bool = True
    serial: bool = True
    allow_fail: bool = False
