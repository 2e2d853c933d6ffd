"""No import cycle inside a package: its modules form layers that a reader can follow.

Every ``import`` counts, at module level or inside a function (a deferred import is still
a dependency), and so does ``if TYPE_CHECKING:``. ``from pkg import name`` is an arrow to the
submodule ``pkg.name`` when there is one, else to ``pkg`` itself.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: The packages whose modules import each other without a cycle.
ACYCLIC = ("planner", "anchoring", "worlds")


def module_names(root: Path) -> dict[str, Path]:
    """Return the dotted name of every module under the package folder ``root``."""
    names: dict[str, Path] = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names[".".join(parts)] = path
    return names


def import_graph(root: Path) -> dict[str, set[str]]:
    """Return, for each module of the package at ``root``, the package modules it imports."""
    modules = module_names(root)
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*up, *([node.module] if node.module else [])])
                targets = [
                    f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                    for alias in node.names
                ]
            graph[name].update(t for t in targets if t in modules and t != name)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """Return one import cycle of ``graph`` (its modules, the first repeated last), or None.

    >>> find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}})
    ['a', 'b', 'c', 'a']
    >>> find_cycle({"a": {"b"}, "b": set()}) is None
    True
    """
    state: dict[str, int] = {}  # 1 on the current path, 2 done
    for start in sorted(graph):
        if start in state:
            continue
        path = [start]
        stack = [iter(sorted(graph[start]))]
        state[start] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
                continue
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state:
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph[nxt])))
    return None


@pytest.mark.parametrize("package", ACYCLIC)
def test_no_import_cycle_inside_the_package(package: str) -> None:
    cycle = find_cycle(import_graph(ROOT / package))
    assert cycle is None, " -> ".join(cycle or [])


#: planner's layers, top first, as planner/README.md lists them: each imports only those
#: before it.
PLANNER_LAYERS = (
    "plan",
    "formula",
    "sexpr",
    "lazy",
    "grounding",
    "reading",
    "belief",
    "classical",
    "validation",
    "search",
    "formats",
    "deadline",
    "solve",
    "up",
    "bench",
)


def test_planner_layers_import_only_layers_above_them() -> None:
    graph = import_graph(ROOT / "planner")
    layers = {name for name in graph if name.count(".") >= 1}
    layer_of = {name: name.split(".")[1] for name in layers}
    assert set(layer_of.values()) == set(PLANNER_LAYERS), "list every layer"
    for name, imported in graph.items():
        if name not in layer_of:
            continue  # the facade, planner/__init__.py, imports every layer
        mine = PLANNER_LAYERS.index(layer_of[name])
        for target in imported - {"planner"}:
            theirs = PLANNER_LAYERS.index(layer_of[target])
            assert theirs <= mine, f"{name} imports {target}, a layer below it"


def test_the_cycle_finder_sees_a_deferred_and_a_relative_import(tmp_path: Path) -> None:
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "a.py").write_text("from . import b\n")
    (pkg / "sub" / "b.py").write_text("def f():\n    from pkg.sub.a import g\n")
    (pkg / "c.py").write_text("import pkg.sub.a\n")
    graph = import_graph(pkg)
    assert graph["pkg.c"] == {"pkg.sub.a"}
    assert find_cycle(graph) == ["pkg.sub.a", "pkg.sub.b", "pkg.sub.a"]
