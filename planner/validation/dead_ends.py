"""Decide whether one fully known world admits a classical plan, by search in its states.

The validator accepts a fail leaf (``(:fail)``) only in worlds that truly have no plan: with
every hidden atom known, the world is a classical problem, and it has no plan exactly when no
state reachable from its initial state satisfies the goal. Breadth-first search over the
ground task's ``int`` states decides that exactly while the reachable states are few; beyond
``limit`` states the answer is "unknown", never a guess.
"""

from __future__ import annotations

from collections import deque

from planner.grounding.ground import GroundTask

#: States expanded per world before the answer is "unknown".
DEFAULT_LIMIT = 200_000


def has_plan(task: GroundTask, state: int, limit: int = DEFAULT_LIMIT) -> bool | None:
    """Return whether some sequence of actions leads ``state`` to the goal (its world known).

    Args:
        task: the ground task.
        state: a fully known state (one world).
        limit: states visited before giving up.

    Returns:
        ``True`` or ``False``, or ``None`` when more than ``limit`` states are reachable and
        none of those visited satisfies the goal.

    >>> from planner.grounding.ground import GroundTask
    >>> from planner import formula as fm
    >>> task = GroundTask((("p", ()),), (), fm.atom(0), 0, (), (), (), frozenset(),
    ...                   goal_test=fm.compile_test(fm.atom(0)))
    >>> has_plan(task, 1), has_plan(task, 0)
    (True, False)
    """
    if task.goal_test(state):
        return True
    actions = [a for a in task.actions if a.is_classical]
    seen = {state}
    queue = deque([state])
    while queue:
        current = queue.popleft()
        for action in actions:
            if not action.test(current):
                continue
            nxt = action.apply(current)
            if nxt in seen:
                continue
            if task.goal_test(nxt):
                return True
            if len(seen) >= limit:
                return None
            seen.add(nxt)
            queue.append(nxt)
    return False
