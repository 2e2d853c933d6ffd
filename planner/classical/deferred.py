"""The classical planner as the search first sees it: sizes from counts, built on first call.

:class:`planner.classical.calls.ClassicalPlanner` needs unified-planning's engine layer (its
factory, the compilers, the PDDL planners with asyncio, a PDDL reader built for the children)
before it can answer anything: about a third of ``anchorplan plan``'s whole process on a small
problem. When the in-process search (:mod:`planner.classical.in_process`) answers every query,
none of it is used. :class:`DeferredPlanner` is a
:class:`planner.classical.engines.ClassicalEngine` that builds the real planner on its first
call; until then it answers ``calls`` (0) and ``product`` (:func:`product_size`, from counts)
itself. The plan does not change: the same planner answers the same queries, only later.

This module imports nothing of unified-planning.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from planner.classical.bounds import DEFAULT_PRODUCT, negated_action, product_size
from planner.classical.engines import CallResult, ClassicalEngine, Query
from planner.grounding.ground import GroundTask


class DeferredPlanner:
    """A classical engine that builds its :class:`ClassicalPlanner` on the first call.

    A task with a negated precondition builds it at once: the engine's check that it handles
    negative preconditions (:class:`planner.classical.engines.EngineLimitation`) is then
    raised before the search, as it would be without the deferral.

    Args:
        build: returns the real planner (called once, at most).
        task: the ground task the planner plans for.
        product: the product size asked for (capped by :func:`product_size`).
    """

    def __init__(
        self,
        build: Callable[[], ClassicalEngine],
        task: GroundTask,
        product: int = DEFAULT_PRODUCT,
    ) -> None:
        self._build = build
        self._product = product_size(task, product)
        self._planner: ClassicalEngine | None = None
        if negated_action(task) is not None:
            self.planner()

    @property
    def built(self) -> bool:
        """Return whether the real planner exists (a call was made, or it was needed)."""
        return self._planner is not None

    def planner(self) -> ClassicalEngine:
        """Return the real planner, building it now if it is not yet."""
        if self._planner is None:
            self._planner = self._build()
        return self._planner

    @property
    def calls(self) -> int:
        """Return the engine calls made so far (0 before the planner is built)."""
        return 0 if self._planner is None else self._planner.calls

    @property
    def product(self) -> int:
        """Return the real planner's product size, or the one it will start with."""
        return self._product if self._planner is None else self._planner.product

    def solve(self, queries: Sequence[Query], timeout: float) -> list[CallResult]:
        """Build the planner if needed and solve ``queries`` with it."""
        return self.planner().solve(queries, timeout)
