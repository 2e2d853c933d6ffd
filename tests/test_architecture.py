"""The dependency arrows: planner, anchoring and worlds are independent; executor joins them."""

import ast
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
#: Over the limits while another branch splits them: empty now. An entry that is no
#: longer over the limit fails the test below, so the list cannot go stale.
OVER_THE_LIMIT_FOR_NOW: set[str] = set()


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
    assert found - OVER_THE_LIMIT_FOR_NOW == set(), "split these"
    stale = OVER_THE_LIMIT_FOR_NOW - found
    assert not stale, f"within the limits now: drop {sorted(stale)} from the allow-list"


def test_the_size_checker_sees_long_modules_and_functions(tmp_path: Path) -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(100))
    source = f"def long():\n{body}\n\n\ndef short():\n    return 1\n"
    path = tmp_path / "probe.py"
    path.write_text(source + "\n" * 600)
    assert size_violations(path, tmp_path) == {"probe.py", "probe.py::long"}
    path.write_text(source)
    assert size_violations(path, tmp_path) == {"probe.py::long"}
