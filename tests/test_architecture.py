"""The dependency arrows: planner, anchoring and worlds are independent; executor joins them."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("planner", "anchoring", "worlds", "executor")
ALLOWED = {
    "planner": set(),
    "anchoring": set(),
    "worlds": set(),
    "executor": {"planner", "anchoring", "worlds"},
}
#: Third-party modules a package may not import (the only-importer rules).
FORBIDDEN_EXTERNAL = {
    "anchoring": {"pybullet", "unified_planning", "up_fast_downward", "up_pyperplan"},
    "worlds": {"unified_planning", "up_fast_downward", "up_pyperplan"},
    "executor": {"unified_planning"},
}


def imported_top_levels(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def python_files(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize("package", PACKAGES)
def test_dependencies_point_one_way(package: str) -> None:
    files = python_files(package)
    assert files, f"{package}/ has no modules"
    for path in files:
        imported = imported_top_levels(path)
        wrong = (imported & set(PACKAGES)) - ALLOWED[package] - {package}
        assert not wrong, f"{path.relative_to(ROOT)} imports {sorted(wrong)}"
        banned = imported & FORBIDDEN_EXTERNAL.get(package, set())
        assert not banned, f"{path.relative_to(ROOT)} imports {sorted(banned)}"


def test_the_checker_sees_a_wrong_arrow(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("import worlds.suitcase\nfrom planner import solve\n")
    assert imported_top_levels(bad) == {"worlds", "planner"}


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def test_scenario_folders_are_plug_ins() -> None:
    """The core never imports a scenario's folder; scenarios do not import each other.

    Only the registry (``executor/scenarios/__init__.py``) names the records of
    the folders, by entry point; everything else a scenario holds is reached
    through the entry points of its record.
    """
    scenarios = ROOT / "executor" / "scenarios"
    folders = sorted(
        p.name for p in scenarios.iterdir() if (p / "__init__.py").is_file()
    )
    assert folders, "executor/scenarios/ has no scenario folder"
    for path in python_files("executor"):
        own = (
            path.relative_to(scenarios).parts[0] if scenarios in path.parents else None
        )
        for module in imported_modules(path):
            parts = module.split(".")
            if parts[:2] != ["executor", "scenarios"] or len(parts) < 3:
                continue
            if path == scenarios / "__init__.py" and len(parts) == 3:
                continue  # the registry imports each folder's record
            assert parts[2] == own, f"{path.relative_to(ROOT)} imports {module}"


#: The command line: the only modules that look scenarios up by name.
CLI = ("executor/cli.py", "executor/commands/", "executor/scenarios_pddl.py")


def test_only_the_command_line_imports_the_scenario_registry() -> None:
    """The runner, the reports and the experiments are handed records, not names."""
    for path in python_files("executor"):
        name = path.relative_to(ROOT).as_posix()
        if name.startswith(CLI) or name == "executor/scenarios/__init__.py":
            continue
        registry = {"executor.scenarios"} & imported_modules(path)
        assert not registry, f"{name} imports the scenario registry"


MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100
#: Modules and functions allowed over the limits (none). An entry within the limits
#: fails the test below, so the list cannot go stale.
OVER_THE_LIMIT: set[str] = set()


def size_violations(path: Path, root: Path = ROOT) -> set[str]:
    """Return the module (over 600 lines) and the functions (over 100) of ``path``.

    A function's length runs from its ``def`` line to its last line, docstring
    included, decorators not.
    """
    name = path.relative_to(root).as_posix()
    source = path.read_text()
    found = {name} if len(source.splitlines()) > MAX_MODULE_LINES else set()
    for node in ast.walk(ast.parse(source, filename=name)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            assert node.end_lineno is not None
            if node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES:
                found.add(f"{name}::{node.name}")
    return found


def test_no_module_over_600_lines_no_function_over_100() -> None:
    found = set().union(
        *(size_violations(p) for k in PACKAGES for p in python_files(k))
    )
    assert found - OVER_THE_LIMIT == set(), "split these"
    stale = OVER_THE_LIMIT - found
    assert not stale, f"within the limits: drop {sorted(stale)} from the allow-list"


def test_the_size_checker_sees_long_modules_and_functions(tmp_path: Path) -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(100))
    source = f"def long():\n{body}\n\n\ndef short():\n    return 1\n"
    path = tmp_path / "probe.py"
    path.write_text(source + "\n" * 600)
    assert size_violations(path, tmp_path) == {"probe.py", "probe.py::long"}
    path.write_text(source)
    assert size_violations(path, tmp_path) == {"probe.py::long"}


#: The layers of ``executor/``, lowest first: a module imports only its own layer
#: and those below it. A name is a module or a package (all its modules); a
#: module is in the layer of the longest name that covers it.
EXECUTOR_LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "foundation",
        (
            "executor",
            "executor.arguments",
            "executor.configuration",
            "executor.context",
            "executor.double",
            "executor.errors",
            "executor.knowledge",
            "executor.output_files",
            "executor.percepts",
            "executor.plans",
            "executor.port",
            "executor.progress",
            "executor.sensing",
            "executor.symbols",
            "executor.trace",
            "executor.workers",
        ),
    ),
    ("resolution", ("executor.resolution",)),
    ("skills", ("executor.skills",)),
    ("core", ("executor.core",)),
    ("verification", ("executor.verification",)),
    (
        "application",
        (
            "executor.api",
            "executor.bench",
            "executor.experiments",
            "executor.report",
            "executor.runner",
            "executor.scenario",
            "executor.scenarios",
            "executor.scenarios_pddl",
        ),
    ),
    ("cli", ("executor.cli", "executor.commands")),
)


def module_names(package: Path, root: Path = ROOT) -> dict[str, Path]:
    """Return dotted module name -> file for every module under ``package``."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def import_graph(package: Path, root: Path = ROOT) -> dict[str, set[str]]:
    """Return module -> the modules of the same package it imports.

    Every import counts, wherever it is (inside a function, under
    ``TYPE_CHECKING``): a lazy import hides a cycle from the interpreter, not
    from a reader. ``from a.b import c`` is an import of ``a.b.c`` when that is
    a module, else of ``a.b``.
    """
    modules = module_names(package, root)
    top = package.name
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        base = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                stem = base[: len(base) - node.level + 1] if node.level else []
                module = ".".join([*stem, *([node.module] if node.module else [])])
                targets = [
                    f"{module}.{alias.name}"
                    if f"{module}.{alias.name}" in modules
                    else module
                    for alias in node.names
                ]
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target and target != name and target.split(".")[0] == top:
                    graph[name].add(target)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Return the import cycles of ``graph`` (strongly connected components > 1).

    >>> cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}})
    [['a', 'b']]
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                work.append((child, iter(sorted(graph[child]))))
            elif child in stack:
                low[node] = min(low[node], index[child])
    return sorted(found)


def layer_of(module: str) -> int:
    """Return the index in :data:`EXECUTOR_LAYERS` of the layer ``module`` is in.

    Raises:
        KeyError: If no layer covers the module.
    """
    best = None
    for rank, (_, names) in enumerate(EXECUTOR_LAYERS):
        for name in names:
            covers = module == name or module.startswith(name + ".")
            if covers and (best is None or len(name) > len(best[1])):
                best = (rank, name)
    if best is None:
        raise KeyError(f"{module} is in no layer of EXECUTOR_LAYERS: place it")
    return best[0]


def test_the_executor_has_no_import_cycle() -> None:
    found = cycles(import_graph(ROOT / "executor"))
    assert found == [], f"import cycles in executor/: {found}"


def test_no_executor_module_imports_a_layer_above_its_own() -> None:
    """The core never imports the phases, a scenario, the CLI or a report."""
    graph = import_graph(ROOT / "executor")
    up = [
        f"{module} ({EXECUTOR_LAYERS[layer_of(module)][0]}) imports {target} "
        f"({EXECUTOR_LAYERS[layer_of(target)][0]})"
        for module, targets in sorted(graph.items())
        for target in sorted(targets)
        if layer_of(target) > layer_of(module)
    ]
    assert up == []


def test_the_step_runner_imports_no_phase() -> None:
    graph = import_graph(ROOT / "executor")
    core = [m for m in graph if m.startswith("executor.core")]
    assert core and all(
        not t.startswith("executor.verification") for m in core for t in graph[m]
    )


def test_the_graph_checker_sees_cycles_lazy_imports_and_up_imports(
    tmp_path: Path,
) -> None:
    package = tmp_path / "executor"
    (package / "core").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "core" / "__init__.py").write_text("")
    (package / "core" / "a.py").write_text("from executor.core import b\n")
    (package / "core" / "b.py").write_text(
        "def f():\n    from .a import x\n    from executor.cli import main\n"
    )
    (package / "cli.py").write_text("import json\n")
    graph = import_graph(package, tmp_path)
    assert graph["executor.core.a"] == {"executor.core.b"}
    assert graph["executor.core.b"] == {"executor.core.a", "executor.cli"}
    assert cycles(graph) == [["executor.core.a", "executor.core.b"]]
    assert layer_of("executor.core.b") < layer_of("executor.cli")


def test_no_function_takes_the_whole_executor() -> None:
    """Phases get the port, skills their context; ``Executor`` builds with <= 6."""
    takers = []
    for path in python_files("executor"):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            arguments = node.args
            for arg in [*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs]:
                annotation = (
                    "" if arg.annotation is None else ast.unparse(arg.annotation)
                )
                if re.search(r"\bExecutor\b", annotation):
                    takers.append(f"{path.relative_to(ROOT)}::{node.name}({arg.arg})")
    assert takers == []
    tree = ast.parse((ROOT / "executor" / "core" / "executor.py").read_text())
    (init,) = [
        node
        for cls in ast.walk(tree)
        if isinstance(cls, ast.ClassDef) and cls.name == "Executor"
        for node in cls.body
        if isinstance(node, ast.FunctionDef) and node.name == "__init__"
    ]
    given = [*init.args.args[1:], *init.args.kwonlyargs]
    assert len(given) <= 6, [a.arg for a in given]


def test_pybullet_is_imported_through_worlds_bullet_only():
    """Its import prints a banner on stderr, which worlds/bullet.py keeps off."""
    offenders = [
        str(path.relative_to(ROOT))
        for package in PACKAGES
        for path in python_files(package)
        if path != ROOT / "worlds" / "bullet.py"
        and "pybullet" in imported_top_levels(path)
    ]
    assert offenders == []
