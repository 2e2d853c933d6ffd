"""Conditional planning for contingent PDDL problems, on top of unified-planning.

The only package of anchorplan that imports ``unified_planning``. The facade is
:func:`solve` (a ``Problem``/``ContingentProblem`` in, a :class:`PlanResult` out) and
:func:`validate`; :func:`read_problem` reads PDDL (also the CLG dialect as distributed).

Names are imported when first used (``planner.FORMATS`` loads the plan formats only, not
unified-planning): ``import planner`` costs nothing, so a command that never plans never pays
for the planner, and one that plans pays for the engine layer only when it calls it. It also
makes the planner one of unified-planning's engines, ``OneshotPlanner(name="anchorplan")``
(:mod:`planner.up.table`), still without importing unified-planning.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

#: Public name -> the module that defines it (the one table of the facade).
_EXPORTS: dict[str, str] = {
    "DEFAULT_ENGINE": "planner.classical.engines",
    "ENGINES": "planner.classical.engines",
    "EngineLimitation": "planner.classical.engines",
    "EngineUnavailable": "planner.classical.engines",
    "available_engines": "planner.classical.engines",
    "FORMATS": "planner.formats.common",
    "PlanFormatError": "planner.formats.common",
    "json_text": "planner.formats.json_plan",
    "node_from_json": "planner.formats.json_plan",
    "node_to_json": "planner.formats.json_plan",
    "plan_from_document": "planner.formats.document",
    "result_to_json": "planner.formats.json_plan",
    "to_dot": "planner.formats.dot",
    "to_lisp": "planner.formats.lisp",
    "to_tree": "planner.formats.tree",
    "GroundTask": "planner.grounding.ground",
    "GroundingError": "planner.grounding.ground",
    "ground": "planner.grounding.ground",
    "PddlError": "planner.reading.pddl",
    "PddlWarning": "planner.reading.pddl",
    "read_problem": "planner.reading.pddl",
    "read_problem_text": "planner.reading.pddl",
    "ActionNode": "planner.plan",
    "FAIL": "planner.plan",
    "FailNode": "planner.plan",
    "Node": "planner.plan",
    "Plan": "planner.plan",
    "SenseNode": "planner.plan",
    "plan_stats": "planner.plan",
    "PlanResult": "planner.solve",
    "Status": "planner.solve",
    "solve": "planner.solve",
    "solve_files": "planner.solve",
    "UnsolvableProof": "planner.search.limits",
    "ValidationReport": "planner.validation.validate",
    "WorldFailure": "planner.validation.validate",
    "validate": "planner.validation.validate",
    "register_engine": "planner.up.engine",
}

__all__ = sorted(_EXPORTS)

if TYPE_CHECKING:  # the names as the type checker sees them
    from planner.classical.engines import (  # noqa: F401
        DEFAULT_ENGINE,
        ENGINES,
        EngineLimitation,
        EngineUnavailable,
        available_engines,
    )
    from planner.formats.common import FORMATS, PlanFormatError  # noqa: F401
    from planner.formats.document import plan_from_document  # noqa: F401
    from planner.formats.dot import to_dot  # noqa: F401
    from planner.formats.json_plan import (  # noqa: F401
        json_text,
        node_from_json,
        node_to_json,
        result_to_json,
    )
    from planner.formats.lisp import to_lisp  # noqa: F401
    from planner.formats.tree import to_tree  # noqa: F401
    from planner.grounding.ground import GroundingError, GroundTask, ground  # noqa: F401
    from planner.plan import (  # noqa: F401
        FAIL,
        ActionNode,
        FailNode,
        Node,
        Plan,
        SenseNode,
        plan_stats,
    )
    from planner.reading.pddl import (  # noqa: F401
        PddlError,
        PddlWarning,
        read_problem,
        read_problem_text,
    )
    from planner.search.limits import UnsolvableProof  # noqa: F401
    from planner.solve import PlanResult, Status, solve, solve_files  # noqa: F401
    from planner.up.engine import register_engine  # noqa: F401
    from planner.validation.validate import ValidationReport, WorldFailure, validate  # noqa: F401


def _prepare_unified_planning() -> None:
    from planner.lazy import networkx_hook
    from planner.up import table

    networkx_hook.defer()  # before anything imports unified-planning
    table.announce()  # OneshotPlanner(name="anchorplan") from now on


_prepare_unified_planning()


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'planner' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})


class _Facade(types.ModuleType):
    """The package module: a submodule import never hides a facade function of its name.

    Importing ``planner.solve`` (the module) sets the package attribute ``solve``; the
    facade's ``planner.solve`` stays the function the package names.
    """

    def __setattr__(self, name: str, value: Any) -> None:
        if isinstance(value, types.ModuleType) and _EXPORTS.get(name) == value.__name__:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Facade
