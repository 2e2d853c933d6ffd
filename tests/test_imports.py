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


def _modules_after(*argv: str, probe: str = PROBE) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", probe, *argv],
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
    assert not {"planner.solve", "planner.search.conditional", "planner.classical.calls"} & loaded


def test_plan_help_loads_no_engine_layer():
    loaded = _modules_after("plan", "--help")
    assert "unified_planning.engines" not in loaded
    assert "planner.classical.calls" not in loaded


#: What planning a small problem never needs: unified-planning's engine layer (its factory,
#: every installed engine, asyncio, ConfigSpace and scipy for engine tuning), numpy, and
#: networkx (unified-planning imports it for causal graphs and partial-order plans).
ENGINE_LAYER = (
    "unified_planning.engines",
    "unified_planning.shortcuts",
    "up_fast_downward",
    "up_pyperplan",
    "ConfigSpace",
    "scipy",
    "asyncio",
    "numpy",
    "networkx",
    "pybullet",
)


def _engine_layer(loaded: set[str]) -> set[str]:
    return {
        m for m in loaded if any(m == e or m.startswith(f"{e}.") for e in ENGINE_LAYER)
    }


def test_plan_answered_in_process_loads_no_engine_layer():
    # The suitcase scenario: every classical query is answered by the in-process search.
    loaded = _modules_after("plan")
    assert "planner.search.conditional" in loaded  # it did plan
    assert not _engine_layer(loaded)
    assert "planner.classical.calls" not in loaded
    # The problem is read from its S-expressions into what the grounder reads, and no
    # engine is called: no unified-planning at all, so no PDDL grammar and no pyparsing.
    assert not {m for m in loaded if m.split(".")[0] == "unified_planning"}
    assert not {m for m in loaded if m.split(".")[0] == "pyparsing"}


def test_import_planner_and_read_a_problem_load_no_engine_layer():
    probe = (
        "import json, sys, planner; "
        "from executor.scenarios_pddl import DEFAULT_SCENARIO, scenario_files; "
        "planner.read_problem(*scenario_files(DEFAULT_SCENARIO)); "
        "import planner.solve, planner.validation.validate; "
        "print(json.dumps(sorted(sys.modules)))"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=True,
    )
    assert not _engine_layer(set(json.loads(done.stdout.splitlines()[-1])))


def test_the_facade_keeps_its_functions_when_their_modules_are_imported():
    probe = (
        "import planner, planner.solve, planner.validation.validate; "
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


def test_unified_planning_gets_networkx_when_it_uses_it():
    probe = (
        "import sys, planner; "
        "import unified_planning.model.problem as problem; "
        "from unified_planning.plans import partial_order_plan as po; "
        "assert 'networkx' not in sys.modules; "
        "g = problem.nx.DiGraph(); g.add_edge(1, 2); "
        "import networkx as real; "
        "print(type(g) is real.DiGraph, list(po.nx.topological_sort(g)) == [1, 2], "
        "problem.nx.DiGraph is real.DiGraph, sys.modules['networkx'] is real)"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=True,
    )
    assert done.stdout.split() == ["True"] * 4


def test_reading_pddl_loads_no_writer_until_one_is_asked_for():
    probe = (
        "import sys, planner; "
        "from executor.scenarios_pddl import DEFAULT_SCENARIO, scenario_files; "
        "planner.read_problem(*scenario_files(DEFAULT_SCENARIO)); "
        "before = {m for m in sys.modules if 'writer' in m or 'anml' in m}; "
        "import pyparsing; packrat = pyparsing.ParserElement._packratEnabled; "
        "from unified_planning.io import PDDLWriter, PDDLReader; "
        "import unified_planning.io as io; "
        "print(sorted(before) == [], packrat, PDDLWriter.__name__, "
        "'ANMLReader' in vars(io))"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=True,
    )
    # The ANML grammar turns pyparsing's packrat cache on: reading PDDL did not load it.
    assert done.stdout.split() == ["True", "False", "PDDLWriter", "True"]


def test_the_knob_table_and_the_scenario_records_load_no_simulator() -> None:
    loaded = _modules_after(
        "scenarios", probe="import worlds.knobs, executor.scenarios\n" + PROBE
    )
    assert not {"pybullet", "numpy"} & loaded
