"""The library run's truth: every book catalogued and on the second shelf.

The task is the whole cart (every cart, with ``--carts``); ``world.book_states()``
is every book's true end state, the replaced carts' books included. A failure
stating that the robot does not hold a book is denied when the gripper truly
holds it (``world.held_object()``).
"""

from __future__ import annotations

import re
from typing import Any

from executor.experiments.robustness.truth import Verdict

#: A failure stating what the gripper does not hold.
_NOT_HOLDING = re.compile(r"the robot is not holding (\S+)")


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether every book is truly catalogued and on the second shelf.

    Args:
        world: The open library world (its evaluator-only truth).
        trace: The run's trace (unused).
        report: The run's report (its failure cause).
    """
    states = world.book_states()
    done = sum(s.catalogued and s.on_second_shelf for s in states.values())
    denied = ""
    match = None if report.success else _NOT_HOLDING.search(report.reason)
    if match and world.held_object() == match.group(1):
        denied = f"the robot is not holding {match.group(1)}: the gripper holds it"
    return Verdict(
        bool(states) and done == len(states),
        f"{done}/{len(states)} books catalogued on the second shelf",
        denied=denied,
    )
