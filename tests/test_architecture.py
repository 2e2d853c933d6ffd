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


MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100
#: Over the limits while other branches split them; the lead removes each entry as its
#: split lands (an entry that is no longer over the limit fails the test below).
OVER_THE_LIMIT_FOR_NOW = {
    "planner/classical.py",  # 648 lines: being split on another branch
    "planner/validate.py::validate",  # 104 lines: being split on another branch
}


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
    found = set().union(*(size_violations(p) for k in PACKAGES for p in python_files(k)))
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
