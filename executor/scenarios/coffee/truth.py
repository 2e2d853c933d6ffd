"""The coffee run's truth: the gripper truly holds the cup of coffee.

The world drew which cup holds coffee (``world.coffee_in``); what the gripper
holds at the end is ``world.held_object()``; both are evaluator-only.
"""

from __future__ import annotations

from typing import Any

from executor.experiments.robustness.truth import Verdict


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether the gripper truly holds the cup of coffee.

    Args:
        world: The open coffee world (its evaluator-only truth).
        trace: The run's trace (unused).
        report: The run's report (unused).
    """
    held = world.held_object()
    return Verdict(
        held is not None and held == world.coffee_in,
        f"holds {held or 'nothing'}, coffee in {world.coffee_in}",
    )
