"""unified-planning's global environment, with its engine factory built on first use.

unified-planning 1.3's ``Environment()`` imports the whole engine layer and builds the
:class:`unified_planning.engines.Factory`, which imports every installed engine
(fast-downward's translator, pyperplan, ...; asyncio for the PDDL planners; ConfigSpace and
scipy.stats for engine tuning): most of ``anchorplan plan``'s start-up, for reading a PDDL
problem that needs none of it. :func:`global_environment` makes the global environment a
:class:`DeferredFactoryEnvironment`: the same environment, whose ``factory`` is built when
first asked (an engine call, :func:`planner.available_engines`, or registering
:mod:`planner.up.engine`). An environment that exists already is left as it is.
"""

from __future__ import annotations

import sys
from typing import Any

from unified_planning.environment import Environment


class DeferredFactoryEnvironment(Environment):
    """An ``Environment`` whose engine factory is built on first use of :attr:`factory`.

    Every other member is built as ``Environment.__init__`` builds it (unified-planning
    1.3); the planner's tests compare the two environments' members.
    """

    def __init__(self) -> None:  # noqa: D107 (not calling super: that builds the factory)
        import unified_planning.model
        import unified_planning.model.type_manager
        import unified_planning.model.walkers

        model = unified_planning.model
        walkers = unified_planning.model.walkers
        self._type_manager = unified_planning.model.type_manager.TypeManager()
        self._factory: Any = None
        self._tc = walkers.TypeChecker(self)
        self._expression_manager = model.ExpressionManager(self)
        self._free_vars_oracle = model.FreeVarsOracle()
        self._simplifier = walkers.Simplifier(self)
        self._substituter = walkers.Substituter(self)
        self._free_vars_extractor = walkers.FreeVarsExtractor()
        self._names_extractor = walkers.NamesExtractor()
        self._credits_stream: Any = sys.stdout
        self._error_used_name = True

    @property
    def factory(self) -> Any:
        """Return the engine factory, importing the engine layer and building it now if needed."""
        if self._factory is None:
            from planner.lazy import configspace

            configspace.defer()  # before the engine layer imports it
            import unified_planning.engines

            self._factory = unified_planning.engines.Factory(self)
        return self._factory

    @property
    def factory_built(self) -> bool:
        """Return whether the engine factory exists yet."""
        return self._factory is not None


def global_environment() -> Environment:
    """Return unified-planning's global environment, creating a deferred-factory one if none."""
    import unified_planning.environment as up_environment

    if up_environment.GLOBAL_ENVIRONMENT is None:
        up_environment.GLOBAL_ENVIRONMENT = DeferredFactoryEnvironment()
    return up_environment.get_environment()
