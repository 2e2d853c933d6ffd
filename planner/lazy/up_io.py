"""unified-planning's PDDL reader without the rest of its ``io`` package until that is used.

``unified_planning/io/__init__.py`` imports, beside the PDDL reader, the PDDL, ANML and
MA-PDDL writers and the ANML reader, and with them unified-planning's ``plans`` modules:
about a fifth of what ``import unified_planning.io`` costs, none of it needed to read PDDL.
:func:`pddl_reader` puts a stand-in for the package into ``sys.modules`` (same name, path and
spec, so its submodules import as usual) and imports ``unified_planning.io.pddl_reader``
alone. The first attribute asked of the stand-in that is not a loaded submodule (``from
unified_planning.io import PDDLWriter``) runs the package's real ``__init__`` in it, so the
package then is what it always is.

It also keeps pyparsing's packrat cache off: ``unified_planning/io/anml_grammar.py`` turns it
on for every grammar of the process when it is imported, and unified-planning's PDDL grammar
parses 2-2.7 times slower with it (CPU seconds reading wumpus10: 1.6 with, 0.6 without;
localize13: 2.8 and 1.5). The parse is the same: packrat only memoises.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from typing import Any

_NAME = "unified_planning.io"


class _Package(types.ModuleType):
    """The ``unified_planning.io`` package, its ``__init__`` run on first use."""

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or self.__dict__.get("_initialised__"):
            raise AttributeError(name)
        self.__dict__["_initialised__"] = True
        spec = self.__spec__
        assert spec is not None and spec.loader is not None
        spec.loader.exec_module(self)
        return getattr(self, name)


def pddl_reader() -> type:
    """Return ``unified_planning.io.PDDLReader``, importing the package's reader alone.

    When the package is loaded already (or cannot be found as a plain package), it is
    imported as usual.
    """
    if _NAME not in sys.modules:
        importlib.import_module("unified_planning")
        spec = importlib.util.find_spec(_NAME)
        if (
            spec is not None
            and spec.loader is not None
            and spec.submodule_search_locations is not None
        ):
            package = _Package(_NAME)
            package.__spec__ = spec
            package.__path__ = list(spec.submodule_search_locations)
            package.__file__ = spec.origin
            package.__loader__ = spec.loader
            package.__package__ = _NAME
            sys.modules[_NAME] = package
            sys.modules["unified_planning"].io = package  # type: ignore[attr-defined]
    module = importlib.import_module(f"{_NAME}.pddl_reader")
    return module.PDDLReader  # type: ignore[no-any-return]
