"""The suitcase run's truth: the robot truly ends before the labelled case.

The task's goal is to be near the small black suitcase with the white label.
The world drew which case carries it (``world.labelled``, evaluator-only); the
robot's true end pose says which case it stands before (:func:`faced`).
"""

from __future__ import annotations

from typing import Any

from executor.experiments.robustness.truth import Verdict
from executor.scenarios.suitcase.experiment import faced


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether the robot truly stands before the labelled case.

    In a world where no case carries the label (``--variant seed``), nothing
    is the labelled case, so no end pose is a success.

    Args:
        world: The open suitcase world (its evaluator-only truth).
        trace: The run's trace (unused: the end pose says it all).
        report: The run's report (unused).
    """
    before = faced(world)
    return Verdict(
        before is not None and before == world.labelled,
        f"label on {world.labelled}, robot before {before or 'no case'}",
    )
