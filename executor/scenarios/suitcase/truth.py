"""The suitcase run's truth: the robot truly ends before the labelled case.

The task's goal is to be near the small black suitcase with the white label.
The world drew which case carries it (``world.labelled``, evaluator-only); the
robot's true end pose says which case it stands before (:func:`faced`); a case
a person took away (``world.removed``) is no longer there.

Claims scored:

* ``white-label X`` reported sensed: the case the anchor of ``X`` ended on
  (:func:`~executor.experiments.robustness.truth.referent`, else the case the
  robot stands before) carries the label, or not, as the run believes;
* ``near X`` reported sensed: the robot truly stands before the case the
  anchor of ``X`` ended on (:func:`~executor.scenarios.suitcase.experiment.faced`),
  unknown when that anchor ended on no case while the robot stands before one;
* a failure stating that the world contradicts the problem: the default
  problem says b or c carries the label, so this is denied whenever the
  labelled case is still there;
* a failure stating that a goal atom ``white-label X`` is false: denied when
  the case of ``X`` carries the label;
* a failure saying case ``X`` is gone, or out of sight: denied when ``X`` is
  still there and in the head camera's image.
"""

from __future__ import annotations

import math
import re
from typing import Any

from executor.experiments.robustness.truth import (
    Verdict,
    claims_contradiction,
    false_claims,
    gone_denied,
    referent,
    sensed_atoms,
)
from executor.scenarios.suitcase.experiment import faced

#: The cases (the world's objects and the problem's symbols).
CASES = ("a", "b", "c")

#: A failure stating that a label atom is false.
_FALSE_ATOM = re.compile(r"goal atom (white-label \w+) \(\w+\) is false")


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether the robot truly stands before the labelled case, and its claims.

    In a world where no case carries the label (``--variant seed``), nothing
    is the labelled case, so no end pose is a success.

    Args:
        world: The open suitcase world (its evaluator-only truth).
        trace: The run's trace (the anchors' last estimates).
        report: The run's report (its goal atoms and failure cause).
    """
    labelled = world.labelled if world.labelled not in world.removed else None
    before = faced(world)
    claims = []
    for predicate, args, belief in sensed_atoms(report):
        if predicate == "white-label" and len(args) == 1:
            case = _case(world, trace, args[0], before)
            truth = None if case is None else case == labelled
            why = f"{args[0]} is {case or 'no case'}, label on {labelled or 'no case'}"
            claims.append((f"white-label {args[0]}", belief, truth, why))
        if predicate == "near" and len(args) == 1:
            claims.append(_near(world, trace, args[0], before, belief))
    return Verdict(
        before is not None and before == labelled,
        f"label on {labelled or 'no case'}, robot before {before or 'no case'}",
        false_claims=false_claims(claims),
        denied="" if report.success else _denied(world, trace, report, labelled),
    )


def _case(world: Any, trace: Any, symbol: str, before: str | None) -> str | None:
    """Return the case the symbol's anchor ended on (else the one faced)."""
    return referent(world, trace, symbol, CASES) or before


def _near(
    world: Any, trace: Any, symbol: str, before: str | None, belief: bool
) -> tuple[str, bool, bool | None, str]:
    """Return the claim ``near symbol``: the robot stands before the symbol's case."""
    case = referent(world, trace, symbol, CASES)
    if before is None:
        truth: bool | None = False
    else:
        truth = None if case is None else case == before
    pose = world.true_pose()
    where = ""
    if case is not None:
        x, y, _ = world.true_position(case)
        where = f", {math.hypot(x - pose.x, y - pose.y):.2f} m from {case}"
    why = f"{symbol} is {case or 'no case'}, robot before {before or 'no case'}{where}"
    return (f"near {symbol}", belief, truth, why)


def _gone_cases(reason: str) -> list[str]:
    """Return the cases a cause speaks of, by the symbols its clauses begin with.

    >>> _gone_cases("c: nothing in view matches ...; b: no percept (gone, or out of sight)")
    ['b', 'c']
    """
    return [c for c in CASES if re.search(rf"(?:^|; ){c}: ", reason)]


def _denied(world: Any, trace: Any, report: Any, labelled: str | None) -> str:
    """Return what of the failure's cause the truth denies ("" for nothing)."""
    reason = report.reason
    if claims_contradiction(reason) and world.variant == "default" and labelled:
        return f"the world contradicts the problem: it does not, the label is on {labelled}"
    gone = gone_denied(world, reason, _gone_cases(reason))
    if gone:
        return gone
    match = _FALSE_ATOM.search(reason)
    if match:
        symbol = match.group(1).split()[1]
        case = _case(world, trace, symbol, faced(world))
        if case is not None and case == labelled:
            return f"{match.group(1)} is false: {symbol} is {case}, which has the label"
    return ""
