"""Conditional planning for contingent PDDL problems, on top of unified-planning.

The only package of anchorplan that imports ``unified_planning``. The facade is
:func:`solve` (a ``Problem``/``ContingentProblem`` in, a :class:`PlanResult` out) and
:func:`validate`; :func:`read_problem` reads PDDL (also the CLG dialect as distributed).
"""

from planner.classical_engines import (
    DEFAULT_ENGINE,
    ENGINES,
    EngineUnavailable,
    available_engines,
)
from planner.formats import (
    FORMATS,
    PlanFormatError,
    node_from_json,
    node_to_json,
    plan_from_document,
    result_to_json,
    to_dot,
    to_lisp,
    to_tree,
)
from planner.grounding import GroundingError, GroundTask, ground
from planner.pddl import PddlError, read_problem, read_problem_text
from planner.plan import FAIL, ActionNode, FailNode, Node, Plan, SenseNode, plan_stats
from planner.solve import PlanResult, Status, solve, solve_files
from planner.validate import ValidationReport, WorldFailure, validate


def register_engine(environment=None) -> None:  # type: ignore[no-untyped-def]
    """Add the ``"anchorplan"`` engine to unified-planning's factory (idempotent).

    Then ``OneshotPlanner(name="anchorplan")`` solves a ``ContingentProblem`` and returns a
    ``ContingentPlan`` (:mod:`planner.up_engine`).
    """
    from planner.up_engine import register_engine as register

    register(environment)


__all__ = [
    "DEFAULT_ENGINE",
    "ENGINES",
    "FAIL",
    "FORMATS",
    "ActionNode",
    "EngineUnavailable",
    "FailNode",
    "GroundTask",
    "GroundingError",
    "Node",
    "PddlError",
    "Plan",
    "PlanFormatError",
    "PlanResult",
    "SenseNode",
    "Status",
    "ValidationReport",
    "WorldFailure",
    "available_engines",
    "ground",
    "node_from_json",
    "node_to_json",
    "plan_from_document",
    "plan_stats",
    "read_problem",
    "read_problem_text",
    "register_engine",
    "result_to_json",
    "solve",
    "solve_files",
    "to_dot",
    "to_lisp",
    "to_tree",
    "validate",
]
