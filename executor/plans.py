"""Plans by PDDL text, shared between runs, and the one plan-to-Lisp helper."""

from __future__ import annotations

import planner
from executor.errors import SetupError
from planner.plan import iter_nodes


def plan_text(plan: planner.Node | None) -> str:
    """Return a plan in the seed paper's Lisp form (``()`` for the empty plan)."""
    return planner.to_lisp(plan) if plan is not None else "()"


class PlanCache:
    """Plans by PDDL text: a plan does not depend on the seed, so runs share it.

    Args:
        engine: The planner's classical engine.
        timeout: Seconds per planning call.
    """

    def __init__(self, engine: str = planner.DEFAULT_ENGINE, timeout: float = 60.0):
        self.engine = engine
        self.timeout = timeout
        self._plans: dict[tuple[str, str, bool], planner.Node | None] = {}

    def __call__(
        self, domain: str, problem: str, *, allow_fail: bool = False
    ) -> planner.Node | None:
        """Return the conditional plan of a problem given as text.

        Args:
            domain: Domain text.
            problem: Problem text.
            allow_fail: End in ``(:fail)`` in the worlds that admit no plan
                (``planner.solve(..., allow_fail=True)``) instead of giving up.

        Raises:
            SetupError: If the problem does not parse or has no plan.
        """
        key = (domain, problem, allow_fail)
        if key not in self._plans:
            try:
                parsed = planner.read_problem_text(domain, problem)
            except planner.PddlError as error:
                raise SetupError(f"bad PDDL: {error}") from None
            # The engine alone (no in-process search first): the scenarios' plans, and
            # so their seeded results, stay those of the engine.
            result = planner.solve(
                parsed,
                engine=self.engine,
                timeout=self.timeout,
                allow_fail=allow_fail,
                in_process=False,
            )
            if result.status is not planner.Status.SOLVED:
                raise SetupError(f"no plan: {result.status.value}: {result.message}")
            self._plans[key] = result.plan
        return self._plans[key]


def fail_leaf_reason(observed: list[tuple[str, bool]]) -> str:
    """Return why a run ends at the plan's ``(:fail)`` leaf, after ``observed``.

    The planner puts that leaf only where it proved that no plan reaches the goal
    (``planner.solve(..., allow_fail=True)``); the reason names the observations
    that led there.

    >>> fail_leaf_reason([("white-label c", False), ("white-label b", False)])
    "the plan's (:fail) leaf: observed (white-label c) false, (white-label b) false, \
and from there no plan reaches the goal"
    """
    seen = ", ".join(f"({a}) {str(v).lower()}" for a, v in observed) or "nothing"
    return (
        f"the plan's (:fail) leaf: observed {seen}, and from there no plan "
        "reaches the goal"
    )


def plan_symbols(plan: planner.Node | None) -> tuple[set[str], set[str]]:
    """Return the action names and the symbol arguments used anywhere in ``plan``."""
    names: set[str] = set()
    symbols: set[str] = set()
    for node in iter_nodes(plan):
        name, *args = node.action.split()  # an action label: name and arguments
        names.add(name)
        symbols.update(args)
    return names, symbols
