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

    Only the registry (``executor/scenarios/__init__.py``) imports the records of
    the folders; everything else a scenario holds is reached through the entry
    points of its record.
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
