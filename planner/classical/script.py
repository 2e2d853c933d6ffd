"""A scripted classical engine: a test double that answers queries in-process.

:class:`ScriptedEngine` satisfies :class:`planner.classical.engines.ClassicalEngine`, so the
conditional search (:mod:`planner.search.conditional`) runs on it without fast-downward,
pyperplan or any child process. Its answers come from a *script*: a function from a query to a
result. Two scripts ship with it: :func:`breadth_first` (a shortest plan, found by breadth-first
search over the ground task, or a proof that none exists) and :func:`from_table` (fixed answers
per state, for steering a test down one path). Every query is recorded, in order, for
assertions.

>>> from planner.classical.engines import CallStatus, Query
>>> engine = ScriptedEngine(from_table({5: (2, 0)}))
>>> [r.status.value for r in engine.solve([Query(5), Query(6)], timeout=1.0)]
['solved', 'unsolvable']
>>> engine.calls, engine.asked
(2, [Query(state=5, goal=None, avoid=0), Query(state=6, goal=None, avoid=0)])
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from planner import formula as fm
from planner.classical.engines import CallResult, CallStatus, Query
from planner.classical.state_space import plan_path
from planner.grounding.ground import GroundTask

#: A script answers one query.
Script = Callable[[Query], CallResult]


class ScriptedEngine:
    """A classical engine whose answers come from ``script``.

    Args:
        script: the answer to each query.
        product: reported to the search as the product size (queries planned in one call);
            it changes how the search batches, never the answers.

    Attributes:
        calls: queries answered so far (one call each).
        asked: every query answered, in order.
    """

    def __init__(self, script: Script, product: int = 1) -> None:
        if product < 1:
            raise ValueError(f"product size must be >= 1, got {product}")
        self.script = script
        self.product = product
        self.calls = 0
        self.asked: list[Query] = []

    def solve(self, queries: Sequence[Query], timeout: float) -> list[CallResult]:
        """Answer ``queries`` in order (``timeout`` is not used: scripts answer at once)."""
        self.asked.extend(queries)
        self.calls += len(queries)
        return [self.script(q) for q in queries]


def from_table(
    plans: Mapping[int, tuple[int, ...] | CallStatus],
    default: CallStatus = CallStatus.UNSOLVABLE,
) -> Script:
    """Return a script answering each state from ``plans``: a plan, or a status.

    Args:
        plans: state -> plan (ground action indices) or the status to answer with.
        default: the status for a state not in ``plans``.
    """

    def script(query: Query) -> CallResult:
        answer = plans.get(query.state, default)
        if isinstance(answer, CallStatus):
            return CallResult(answer, message=f"scripted {answer.value}")
        return CallResult(CallStatus.SOLVED, tuple(answer))

    return script


def breadth_first(task: GroundTask, max_states: int = 100_000) -> Script:
    """Return a script that plans by breadth-first search over ``task``'s classical actions.

    The plan is a shortest one, and the same for the same query (actions are tried in index
    order). A search that exhausts the reachable states answers ``UNSOLVABLE`` (a proof);
    one stopped by ``max_states`` answers ``GAVE_UP``.

    Args:
        task: the ground task whose states the queries name.
        max_states: states visited per query before giving up.
    """
    actions = [a for a in task.actions if a.is_classical]

    def script(query: Query) -> CallResult:
        goal = task.goal_test if query.goal is None else fm.compile_test(query.goal)
        parent: dict[int, tuple[int, int] | None] = {query.state: None}
        layer = [query.state]
        while layer:
            following: list[int] = []
            for state in layer:
                if goal(state):
                    return CallResult(CallStatus.SOLVED, plan_path(parent, state))
                for action in actions:
                    if not action.test(state):
                        continue
                    after = action.apply(state)
                    if after not in parent:
                        parent[after] = (state, action.index)
                        following.append(after)
                if len(parent) > max_states:
                    return CallResult(
                        CallStatus.GAVE_UP, message=f"over {max_states} states"
                    )
            layer = following
        return CallResult(
            CallStatus.UNSOLVABLE,
            message=f"breadth-first search exhausted its {len(parent)} reachable states",
        )

    return script
