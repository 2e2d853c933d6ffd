"""What bounds one engine call, decided from counts: product sizes, memory, negations.

This module imports nothing of unified-planning: the search sizes its calls before any engine
exists (:class:`planner.classical.deferred.DeferredPlanner`).
"""

from __future__ import annotations

from planner.formula import Formula
from planner.grounding.ground import GroundTask

#: Default number of worlds planned in one call (:mod:`planner.classical.product`).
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
    actions = sum(1 for a in task.actions if a.is_classical)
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
        (a.label for a in task.actions if a.is_classical and negates(a.pre)),
        None,
    )
