"""The classical planner as the search first sees it: sizes from counts, built on first call.

:class:`planner.classical.ClassicalPlanner` needs unified-planning's engine layer (its factory,
the compilers, the PDDL planners with asyncio, a PDDL reader built for the children) before it
can answer anything: about a third of ``anchorplan plan``'s whole process on a small problem.
When the in-process search (:mod:`planner.classical_first`) answers every query, none of it is
used. :class:`DeferredPlanner` is a :class:`planner.classical_engines.ClassicalEngine` that
builds the real planner on its first call; until then it answers ``calls`` (0) and ``product``
(:func:`product_size`, from counts) itself. The plan does not change: the same planner answers
the same queries, only later.

This module imports nothing of unified-planning.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from planner.classical_engines import CallResult, ClassicalEngine, Query
from planner.formula import Formula
from planner.grounding import GroundTask

if TYPE_CHECKING:
    from planner.classical import ClassicalPlanner

#: Default number of worlds planned in one call (:mod:`planner.product`).
DEFAULT_PRODUCT = 32
#: Products stay under this many ground atoms (worlds times atoms per world).
PRODUCT_ATOMS = 4000
#: Products stay under this many ground actions (worlds times ordinary actions per world):
#: the engine's translator and search grow faster than the product there (unix4's 4 093
#: actions gain nothing at 3, 6 or 12 worlds).
PRODUCT_ACTIONS = 8000
#: Default address-space limit of one classical call (bytes), children included.
DEFAULT_MEMORY_LIMIT = 4 * 1024**3


def product_size(task: GroundTask, wanted: int = DEFAULT_PRODUCT) -> int:
    """Return how many worlds of ``task`` one product call plans: ``wanted``, capped by size.

    Decided from counts only (atoms and ordinary ground actions per world), so the same task
    gets the same products, hence the same plan, on every run.

    Args:
        task: the ground task.
        wanted: the largest product asked for.
    """
    atoms = len(task.atoms) + len(task.static_true)
    actions = sum(1 for a in task.actions if not a.is_sensing)
    by_atoms = PRODUCT_ATOMS // max(1, atoms)
    by_actions = PRODUCT_ACTIONS // max(1, actions)
    return max(1, min(wanted, by_atoms, by_actions))


def negates(f: Formula) -> bool:
    """Return whether formula ``f`` contains a negation.

    >>> negates(("and", (("atom", 0), ("not", ("atom", 1)))))
    True
    >>> negates(("or", (("atom", 0), ("T",))))
    False
    """
    stack = [f]
    while stack:
        g = stack.pop()
        if g[0] == "not":
            return True
        if g[0] in ("and", "or"):
            stack.extend(g[1])
    return False


def negated_action(task: GroundTask) -> str | None:
    """Return the label of the first ordinary ground action with a negated precondition."""
    return next(
        (a.label for a in task.actions if not a.is_sensing and negates(a.pre)),
        None,
    )


class DeferredPlanner:
    """A classical engine that builds its :class:`ClassicalPlanner` on the first call.

    A task with a negated precondition builds it at once: the engine's check that it handles
    negative preconditions (:class:`planner.classical_engines.EngineLimitation`) is then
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

    @classmethod
    def of(
        cls, problem: Any, task: GroundTask, engine: str, **kw: Any
    ) -> DeferredPlanner:
        """Return a deferred ``ClassicalPlanner(problem, task, engine, **kw)``."""

        def build() -> ClassicalPlanner:
            from planner.classical import ClassicalPlanner

            return ClassicalPlanner(problem, task, engine, **kw)

        return cls(build, task, kw.get("product", DEFAULT_PRODUCT))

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
