"""Run a function on a module right after it is first imported, without importing it.

:func:`after_import` calls ``callback(module)`` at once when the module is loaded already,
else when an ``import`` first executes it: a finder at the front of ``sys.meta_path`` finds
the module as the other finders do and wraps its loader so that ``callback`` runs after the
module's own code. Nothing else is changed; the finder steps aside once the module is loaded.
"""

from __future__ import annotations

import sys
import types
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # importlib.abc costs more than this whole module
    from importlib.abc import Loader
    from importlib.machinery import ModuleSpec

Callback = Callable[[types.ModuleType], None]


class _Loader:
    """The module's own loader, then the callbacks."""

    def __init__(self, loader: Loader, callbacks: list[Callback]) -> None:
        self.loader = loader
        self.callbacks = callbacks

    def __getattr__(self, name: str) -> Any:  # get_source, get_code, ...: the real loader's
        return getattr(self.loader, name)

    def create_module(self, spec: ModuleSpec) -> Any:
        return self.loader.create_module(spec)

    def exec_module(self, module: types.ModuleType) -> None:
        self.loader.exec_module(module)
        for callback in self.callbacks:
            callback(module)


class _Finder:
    """Finds the watched modules as the other finders do, with :class:`_Loader`."""

    def __init__(self) -> None:
        self.watched: dict[str, list[Callback]] = {}

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        callbacks = self.watched.pop(fullname, None)
        if callbacks is None:
            return None
        if not self.watched:
            sys.meta_path.remove(self)
        return wrapped_spec(
            self, fullname, path, target, lambda loader: _Loader(loader, callbacks)
        )


def wrapped_spec(  # type: ignore[no-untyped-def]
    finder, fullname: str, path: Any, target: Any, wrap
) -> Any:
    """Return the spec the other finders give ``fullname``, its loader wrapped by ``wrap``.

    For a finder that runs a module in its own way but finds it as usual: every finder on
    ``sys.meta_path`` but ``finder`` is asked, in order.
    """
    for other in sys.meta_path:
        if other is finder or not hasattr(other, "find_spec"):
            continue
        spec = other.find_spec(fullname, path, target)
        if spec is not None:
            if spec.loader is not None and hasattr(spec.loader, "exec_module"):
                spec.loader = wrap(spec.loader)
            return spec
    return None


_FINDER = _Finder()


def after_import(name: str, callback: Callback) -> None:
    """Call ``callback(module)`` on the module ``name`` now, or after its first import.

    Args:
        name: the module's full dotted name.
        callback: what to do with the module once its own code has run.
    """
    module = sys.modules.get(name)
    if module is not None:
        callback(module)
        return
    _FINDER.watched.setdefault(name, []).append(callback)
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
