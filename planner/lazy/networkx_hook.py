"""unified-planning's modules get networkx when they first use it, not when they are imported.

unified-planning 1.3 imports networkx (about 450 modules, a seventh of ``anchorplan plan``'s
CPU time on a small problem) at the top of ``model/problem.py``, ``plans/*`` and
``io/anml_reader.py``, for causal graphs, partial-order plans and ANML types, none of which
the planner uses. :func:`defer` adds an import hook for ``unified_planning`` modules only:
while one of them executes, ``import networkx`` gives it a stand-in module that imports the
real networkx on the first use of any attribute. ``nx.DiGraph`` read while the module
executes (return and argument annotations) is a placeholder class whose instances are real
``networkx.DiGraph`` ones. Outside those modules, ``import networkx`` is the real package,
unchanged.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from typing import TYPE_CHECKING, Any

from planner.lazy.after_import import wrapped_spec

if TYPE_CHECKING:  # importlib.abc costs more than the rest of ``import planner``
    from importlib.abc import Loader
    from importlib.machinery import ModuleSpec

_NAME = "networkx"
_PREFIX = "unified_planning"


class _DiGraphAnnotation:
    """Read as ``nx.DiGraph`` while a unified-planning module executes; builds the real one."""

    def __new__(cls, *args: Any, **kwargs: Any) -> Any:  # noqa: D102
        return _real().DiGraph(*args, **kwargs)


class _Deferred(types.ModuleType):
    """Stand-in for networkx in unified-planning's modules: the real package on first use."""

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):  # the import system probing: not a use
            raise AttributeError(name)
        if name == "DiGraph" and _STATE["depth"] > 0:
            return _DiGraphAnnotation
        return getattr(_real(), name)


_STAND_IN = _Deferred(_NAME, "networkx, loaded on first use (planner.lazy.networkx_hook)")
_STATE = {"depth": 0}


def _real() -> types.ModuleType:
    """Import the real networkx (with no stand-in in ``sys.modules`` meanwhile)."""
    module = sys.modules.get(_NAME)
    if module is not None and module is not _STAND_IN:
        return module
    if module is _STAND_IN:
        del sys.modules[_NAME]
    try:
        return importlib.import_module(_NAME)
    finally:
        if _STATE["depth"] > 0 and _NAME not in sys.modules:  # pragma: no cover
            sys.modules[_NAME] = _STAND_IN


class _Loader:
    """Runs a unified-planning module with the stand-in as its networkx."""

    def __init__(self, loader: Loader) -> None:
        self.loader = loader

    def __getattr__(
        self, name: str
    ) -> Any:  # get_source, get_code, ...: the real loader's
        return getattr(self.loader, name)

    def create_module(self, spec: ModuleSpec) -> Any:
        return self.loader.create_module(spec)

    def exec_module(self, module: types.ModuleType) -> None:
        if _NAME in sys.modules and sys.modules[_NAME] is not _STAND_IN:
            self.loader.exec_module(module)  # the real one is loaded: nothing to defer
            return
        _STATE["depth"] += 1
        sys.modules[_NAME] = _STAND_IN
        try:
            self.loader.exec_module(module)
        finally:
            _STATE["depth"] -= 1
            if _STATE["depth"] == 0 and sys.modules.get(_NAME) is _STAND_IN:
                del sys.modules[_NAME]


class _Finder:
    """Finds unified-planning modules as the other finders do, with :class:`_Loader`."""

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname != _PREFIX and not fullname.startswith(f"{_PREFIX}."):
            return None
        return wrapped_spec(self, fullname, path, target, _Loader)


_FINDER = _Finder()


def defer() -> None:
    """Install the hook, unless networkx is loaded already, missing, or the hook is in."""
    if _FINDER in sys.meta_path or _NAME in sys.modules:
        return
    if importlib.util.find_spec(_NAME) is None:
        return
    sys.meta_path.insert(0, _FINDER)
