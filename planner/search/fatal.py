"""Conditional effects that destroy the goal for good, turned into preconditions.

wumpus's ``d-dead`` domain lets the robot move anywhere, ``(when (not (safe ?j)) (not
(alive)))``, where ``d`` requires ``(safe ?j)``. The goal needs ``(alive)`` and no action makes
it true again, so a world in which that effect fires can never reach the goal: no valid plan
takes the step where the condition may hold. Adding ``¬condition`` to the precondition (and
dropping the effect, which can then never fire) keeps every plan that reaches the goal in every
world, and makes the search see what it must know first, as in ``d``: a move into a cell not
known to be safe is not known to be applicable, so the walk senses, or goes where sensing
tells, before it.

Exact for plans without fail leaves: a world whose path fires such an effect fails, in the
task as given and in the rewritten one alike. The plan found is valid in the task as given
(its stronger preconditions hold there, and the dropped effect's condition is known false
wherever the step is taken), and is validated there.
"""

from __future__ import annotations

import dataclasses

from planner import formula as fm
from planner.grounding.ground import GroundAction, GroundTask


def fatal_atoms(task: GroundTask) -> int:
    """Return the goal's atoms that must stay true: required, and never added by an action.

    >>> from planner.grounding.ground import GroundTask
    >>> task = GroundTask((("alive", ()), ("gold", ())), (), ("and", (fm.atom(0),
    ...     fm.atom(1))), 1, (), (), (), frozenset())
    >>> bin(fatal_atoms(task))
    '0b11'
    """
    masks = fm.literal_masks(task.goal)
    if masks is None:
        return 0
    needed = masks[0]
    for action in task.actions:
        needed &= ~action.add
        for _, c_add, _ in action.conditional:
            needed &= ~c_add
    return needed


def without_fatal_effects(task: GroundTask) -> GroundTask:
    """Return ``task`` with each goal-destroying conditional effect made a precondition.

    An effect is goal-destroying when it deletes an atom of :func:`fatal_atoms`. The task is
    returned unchanged (the same object) when it has none.
    """
    fatal = fatal_atoms(task)
    if not fatal:
        return task
    actions: list[GroundAction] = []
    changed = False
    for action in task.actions:
        deadly = [c for c in action.conditional if c[2] & fatal and not c[1] & fatal]
        if not deadly:
            actions.append(action)
            continue
        changed = True
        pre = fm.conjoin([action.pre, *(fm.negate(cond) for cond, _, _ in deadly)])
        kept = tuple(c for c in action.conditional if c not in deadly)
        actions.append(
            dataclasses.replace(
                action,
                pre=pre,
                conditional=kept,
                test=fm.compile_test(pre),
                cond_tests=tuple(fm.compile_test(c) for c, _, _ in kept),
            )
        )
    if not changed:
        return task
    return dataclasses.replace(task, actions=tuple(actions))
