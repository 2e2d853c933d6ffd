"""The library run's truth: every book catalogued and on the second shelf.

The task is the whole cart (every cart, with ``--carts``); ``world.book_states()``
is every book's true end state, the replaced carts' books included.
"""

from __future__ import annotations

from typing import Any

from executor.experiments.robustness.truth import Verdict


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether every book is truly catalogued and on the second shelf.

    Args:
        world: The open library world (its evaluator-only truth).
        trace: The run's trace (unused).
        report: The run's report (unused).
    """
    states = world.book_states()
    done = sum(s.catalogued and s.on_second_shelf for s in states.values())
    return Verdict(
        bool(states) and done == len(states),
        f"{done}/{len(states)} books catalogued on the second shelf",
    )
