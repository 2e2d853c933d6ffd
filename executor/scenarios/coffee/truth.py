"""The coffee run's truth: the gripper truly holds the cup of coffee.

The world drew which cup holds coffee (``world.coffee_in``); what the gripper
holds at the end is ``world.held_object()``; a cup a person took away is in
``world.removed``; all are evaluator-only.

Claims scored:

* ``coffee S`` reported sensed: the cup ``S`` denotes (the one held when ``S``
  is held, else the cup the anchor of ``S`` ended on) holds coffee, or not, as
  the run believes;
* a failure stating that the world contradicts the problem (a definite
  description denotes one cup, and two read coffee): denied while the cup of
  coffee is on the table, since the world has exactly one;
* a failure stating that no candidate is coffee: denied when a candidate
  anchored was the cup of coffee;
* a failure saying M of the world model's cups are gone, or out of sight
  (``2 of the 2 objects of class cup the world model has: 12 images in a
  row showed where they are expected and nothing of the class (gone, or out
  of sight)``): denied unless at least M cups were taken away or are not in
  the head camera's current image (``world.in_view``);
* a failure saying M of the world model's cups were not detected in the
  run's cup images i to j (``1 of the 2 objects of class cup the world model
  has were not found where they were expected, nor in any of the run's cup
  images 3 to 9: not detected (gone, moved out of view, or missed by the
  detector)``): denied unless at least M cups were taken away or had no
  percept in any of those images (``world.head_detected``, the evaluator's
  record of the cup each percept was). Cups said *not told apart* from the
  objects of other anchors (percepts lying where those anchors place their
  objects) are a statement of the robot's own bookkeeping, not scored here.
"""

from __future__ import annotations

import re
from typing import Any

from executor.core.outcome import GONE
from executor.experiments.robustness.truth import (
    Verdict,
    candidates_in,
    claims_contradiction,
    false_claims,
    referent,
    sensed_atoms,
)

#: The task's symbol (``executor.scenarios.coffee.TASK``) and the world's cups.
SYMBOL, CUPS = "the-coffee-cup", ("cup1", "cup2")

#: A failure saying the world model's cups gone after images of their places empty.
_CUPS_AWAY = re.compile(
    r"(\d+) of the \d+ objects of class cup the world model has: \d+ images in a "
    r"row showed where they are expected and nothing of the class " + re.escape(GONE)
)

#: A failure saying cups had no percept in a run of the robot's cup images.
_NOT_DETECTED = re.compile(
    r"(\d+) of the \d+ objects of class cup the world model has were not found "
    r"where they were expected, nor in any of the run's cup images (\d+) to (\d+): "
    r"not detected"
)

#: Failure causes that state that no candidate holds coffee.
NONE_IS_COFFEE = ("no candidate is coffee", "found is coffee")


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether the gripper truly holds the cup of coffee, and the claims.

    Args:
        world: The open coffee world (its evaluator-only truth).
        trace: The run's trace (the anchors' last estimates).
        report: The run's report (its goal atoms and failure cause).
    """
    held = world.held_object()
    coffee = world.coffee_in
    claims = []
    for predicate, args, belief in sensed_atoms(report):
        if predicate == "coffee" and len(args) == 1:
            cup = (
                held
                if args[0] == SYMBOL and held
                else referent(world, trace, args[0], CUPS)
            )
            truth = None if cup is None else cup == coffee
            claims.append(
                (
                    f"coffee {args[0]}",
                    belief,
                    truth,
                    f"{args[0]} is {cup}, coffee in {coffee}",
                )
            )
    return Verdict(
        held is not None and held == coffee,
        f"holds {held or 'nothing'}, coffee in {coffee}",
        false_claims=false_claims(claims),
        denied="" if report.success else _denied(world, trace, report, coffee),
    )


def _denied(world: Any, trace: Any, report: Any, coffee: str) -> str:
    """Return what of the failure's cause the truth denies ("" for nothing)."""
    reason = report.reason
    present = coffee not in world.removed
    if claims_contradiction(reason) and present:
        return f"the world contradicts the problem: it does not, only {coffee} holds coffee"
    away = _CUPS_AWAY.search(reason)
    if away:
        there = [c for c in CUPS if c not in world.removed and world.in_view(c)]
        if len(CUPS) - len(there) < int(away.group(1)):
            return (
                f"{away.group(1)} of the cups gone, or out of sight: "
                f"{', '.join(there)} there, in view"
            )
    missed = _NOT_DETECTED.search(reason)
    if missed:
        first, last = int(missed.group(2)), int(missed.group(3))
        shown = set().union(*world.head_detected[first - 1 : last])
        unseen = [c for c in CUPS if c in world.removed or c not in shown]
        if len(unseen) < int(missed.group(1)):
            return (
                f"{missed.group(1)} of the cups not detected in cup images "
                f"{first} to {last}: {', '.join(sorted(shown))} detected there"
            )
    if present and any(phrase in reason for phrase in NONE_IS_COFFEE):
        found = {
            referent(world, trace, s, CUPS)
            for s in [SYMBOL, *candidates_in(trace, SYMBOL)]
        }
        if coffee in found:
            return f"no candidate is coffee: {coffee}, a candidate, holds coffee"
    return ""
