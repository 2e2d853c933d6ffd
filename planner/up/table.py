"""The engine ``anchorplan`` in unified-planning's engine table, after ``import planner``.

unified-planning 1.3 has no plug-in discovery (no entry points): its factory is built from the
table ``unified_planning.engines.factory.DEFAULT_ENGINES`` (name -> module and class, imported
when the factory is built, skipped when missing), its preference list, and the
``[engine NAME]`` sections of an ``up.ini`` file (see *The engine without any import* in
``planner/README.md``). :func:`announce`, which ``import planner`` calls, adds ``anchorplan``
to that table and list, at once if unified-planning's factory module is loaded, else right
after it is (:mod:`planner.lazy.after_import`), and to the global environment's factory if
that is built already. It imports neither unified-planning nor the engine: the engine module
is imported by the factory when it is built, as unified-planning's own engines are.
"""

from __future__ import annotations

import sys
import types

#: The engine's name in unified-planning's factory.
ENGINE_NAME = "anchorplan"
#: Where unified-planning's factory finds the engine class.
ENGINE_MODULE, ENGINE_CLASS = "planner.up.engine", "AnchorplanEngine"
_FACTORY_MODULE = "unified_planning.engines.factory"


def add_to_table(factory_module: types.ModuleType) -> None:
    """Add the engine to the factory module's table and preference list (idempotent)."""
    factory_module.DEFAULT_ENGINES.setdefault(ENGINE_NAME, (ENGINE_MODULE, ENGINE_CLASS))
    preference = factory_module.DEFAULT_ENGINES_PREFERENCE_LIST
    if ENGINE_NAME not in preference:
        preference.append(ENGINE_NAME)  # last: picked by kind where nothing else plans


def announce() -> None:
    """Make ``anchorplan`` one of unified-planning's engines, now or when it is loaded."""
    from planner.lazy.after_import import after_import

    after_import(_FACTORY_MODULE, add_to_table)
    environment_module = sys.modules.get("unified_planning.environment")
    environment = getattr(environment_module, "GLOBAL_ENVIRONMENT", None)
    if environment is None or getattr(environment, "_factory", None) is None:
        return  # the global factory, when built, reads the table
    factory = environment._factory
    if ENGINE_NAME not in factory.engines:
        factory.add_engine(ENGINE_NAME, ENGINE_MODULE, ENGINE_CLASS)
