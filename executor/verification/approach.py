"""Sense one candidate of a disambiguation: after an approach, or from where the robot stands.

The sensing steps are verification's (counted apart from the plan's), and they
decide on agreeing readings only
(:func:`executor.verification.readings.agreeing`): :func:`approach_and_sense`
goes near the candidate first, :func:`confirm` senses from where the robot
stands, and :func:`walk_agreeing` walks a sub-plan so.
"""

from __future__ import annotations

from collections.abc import Sequence

import planner
from executor.core.outcome import StepFailure
from executor.core.phases import PhasePort
from executor.resolution import ResolutionError
from executor.verification.comparison import ReadingLog
from executor.verification.readings import agreeing
from executor.verification.sensors import Sensor


def walk_agreeing(
    port: PhasePort, plan: planner.Plan, sensing: Sequence[Sensor], log: ReadingLog
) -> None:
    """Walk ``plan`` with its sensing skills deciding on agreeing readings only."""
    skills = {s.skill for s in sensing}
    port.walk(plan, {n: agreeing(port.skills[n], log) for n in skills})


def confirm(
    port: PhasePort, atom: str, sensing: Sensor, log: ReadingLog
) -> bool | None:
    """Sense ``atom`` on its candidate, from where it is; None if it cannot be measured.

    The sub-plan's goal left the robot near the candidate: it senses from there
    (another approach would move the robot, and the plan's own later steps with
    it).
    """
    return _verification(port, atom, sensing, log, approach=False)


def approach_and_sense(
    port: PhasePort, candidate: str, atom: str, sensing: Sensor, log: ReadingLog
) -> bool | None:
    """Go near a candidate the sub-plan did not smell and sense ``atom`` on it."""
    del candidate  # named by the atom
    return _verification(port, atom, sensing, log, approach=True)


def _verification(
    port: PhasePort, atom: str, sensing: Sensor, log: ReadingLog, approach: bool
) -> bool | None:
    """Sense ``atom`` (after an approach, if asked); None if it cannot be measured.

    Its steps are verification's, counted apart from the plan's.
    """
    _, candidate = atom.split(" ", 1)
    plan: planner.Node = planner.SenseNode(
        sensing.step(candidate), (atom,), (((True,), None), ((False,), None))
    )
    if approach and "gonear" in port.skills:
        plan = planner.ActionNode(f"gonear {candidate}", plan)
    steps, images = port.state.steps, port.resolver.images
    port.state.verification.sense()
    try:
        port.check(plan)
        walk_agreeing(port, plan, [sensing], log)
    except (StepFailure, ResolutionError) as error:
        port.trace.emit(
            "hypothesis",
            port.time,
            candidate=candidate,
            unverified=str(error),
        )
        return None
    finally:
        port.state.verification.spent(
            acquisitions=port.resolver.images - images, steps=port.state.steps - steps
        )
    value = port.state.observations.get(atom)
    port.trace.emit("hypothesis", port.time, candidate=candidate, confirmed=value)
    return value
