"""A package whose names are imported when first used (PEP 562).

``import anchoring`` costs next to nothing: a name of the package
(``anchoring.find``) imports the module that defines it the first time it is
asked for, so a command that only reads its arguments never loads SciPy or
networkx. A package lists its names once, as the imports of an
``if TYPE_CHECKING:`` block (type checkers and readers see them as usual), and
calls :func:`install`, which reads that block from the package's source.
``from anchoring import find`` and ``anchoring.find`` work as with names
imported eagerly; a submodule (``anchoring.relations``) is imported when it is
asked for as a name.
"""

from __future__ import annotations

import ast
import importlib
import sys
import types
from collections.abc import Mapping
from pathlib import Path
from typing import Any

#: Public name -> (module that defines it, its name there).
Exports = Mapping[str, tuple[str, str]]


def exports_of(source: str) -> dict[str, tuple[str, str]]:
    """Return the names the ``if TYPE_CHECKING:`` blocks of ``source`` import.

    >>> exports_of('''
    ... if TYPE_CHECKING:
    ...     from anchoring.find import find, NotFound as Missing
    ... ''')
    {'find': ('anchoring.find', 'find'), 'Missing': ('anchoring.find', 'NotFound')}
    """
    found: dict[str, tuple[str, str]] = {}
    for node in ast.parse(source).body:
        if not (
            isinstance(node, ast.If)
            and isinstance(node.test, ast.Name)
            and node.test.id == "TYPE_CHECKING"
        ):
            continue
        for statement in node.body:
            if isinstance(statement, ast.ImportFrom) and statement.module:
                for alias in statement.names:
                    found[alias.asname or alias.name] = (statement.module, alias.name)
    return found


class LazyPackage(types.ModuleType):
    """A package module: importing a submodule never hides a name of the same name.

    Importing ``anchoring.find`` (the module) sets the package attribute
    ``find``; the package's ``anchoring.find`` stays the function it names.
    """

    def __setattr__(self, name: str, value: Any) -> None:
        exports: Exports = self.__dict__.get("_exports", {})
        if isinstance(value, types.ModuleType) and name in exports:
            if exports[name][0] == value.__name__:
                return
        super().__setattr__(name, value)


def install(package: str) -> None:
    """Make ``package`` import each name of its ``TYPE_CHECKING`` block when first used.

    A name not among them that is a submodule (``anchoring.relations``) is
    imported as one.

    Args:
        package: The package's module name (its ``__name__``); its
            ``__init__.py`` holds the block.

    Raises:
        ValueError: If a name of the package's ``__all__`` is not in the block.
    """
    module = sys.modules[package]
    exports = exports_of(Path(str(module.__file__)).read_text(encoding="utf-8"))
    missing = sorted(set(module.__dict__.get("__all__", ())) - set(exports))
    if missing:
        raise ValueError(f"{package}: __all__ names what it does not import: {missing}")

    def __getattr__(name: str) -> Any:
        found = exports.get(name)
        if found is None:
            try:
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as error:
                if error.name != f"{package}.{name}":
                    raise
                raise AttributeError(
                    f"module {package!r} has no attribute {name!r}"
                ) from None
        value = getattr(importlib.import_module(found[0]), found[1])
        module.__dict__[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted({*module.__dict__, *exports})

    module.__dict__.update(__getattr__=__getattr__, __dir__=__dir__, _exports=exports)
    module.__class__ = LazyPackage
