"""A command imports what it needs when it needs it: ``--help`` loads no planner."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import json, sys
from executor.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
print(json.dumps(sorted(sys.modules)))
"""


def _modules_after(*argv: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *argv],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=True,
    )
    return set(json.loads(done.stdout.splitlines()[-1]))


def test_help_loads_neither_the_planner_nor_unified_planning():
    loaded = _modules_after("--help")
    assert not {m for m in loaded if m.startswith("unified_planning")}
    assert not {"planner.solve", "planner.search", "planner.classical"} & loaded


def test_plan_help_loads_no_engine_layer():
    loaded = _modules_after("plan", "--help")
    assert "unified_planning.engines" not in loaded
    assert "planner.classical" not in loaded


def test_the_facade_keeps_its_functions_when_their_modules_are_imported():
    probe = (
        "import planner, planner.solve, planner.validate; "
        "from planner.solve import Status; "
        "print(callable(planner.solve), callable(planner.validate), planner.Status is Status)"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=True,
    )
    assert done.stdout.split() == ["True", "True", "True"]
