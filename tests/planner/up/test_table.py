"""``OneshotPlanner(name="anchorplan")`` after ``import planner`` alone, or after no import."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]

#: The keyhunt problem (a sensing action with an effect) built with unified-planning alone.
KEYHUNT = """
from unified_planning.model import ContingentProblem
from unified_planning.model.action import SensingAction
from unified_planning.shortcuts import And, BoolType, Fluent, InstantaneousAction, Object, UserType

box = UserType("box")
near, looked = Fluent("near", BoolType(), b=box), Fluent("looked", BoolType(), b=box)
has_key, holding = Fluent("has_key", BoolType(), b=box), Fluent("holding", BoolType())
boxes = [Object(f"b{i}", box) for i in (1, 2, 3)]
problem = ContingentProblem("keyhunt")
for f in (near, looked, has_key, holding):
    problem.add_fluent(f, default_initial_value=False)
problem.add_objects(boxes)
approach = InstantaneousAction("approach", b=box)
approach.add_effect(near(approach.b), True)
look = SensingAction("look_inside", b=box)
look.add_precondition(near(look.b))
look.add_effect(looked(look.b), True)
look.add_observed_fluent(has_key(look.b))
pick = InstantaneousAction("pick_up", b=box)
pick.add_precondition(And(near(pick.b), looked(pick.b), has_key(pick.b)))
pick.add_effect(holding, True)
problem.add_actions([approach, look, pick])
problem.add_oneof_initial_constraint([has_key(b) for b in boxes])
problem.add_goal(holding)
"""

SOLVE = """
import json
from unified_planning.shortcuts import OneshotPlanner, get_environment
get_environment().credits_stream = None
with OneshotPlanner(name="anchorplan", params={"classical": "pyperplan"}) as engine:
    result = engine.solve(problem)
with OneshotPlanner(problem_kind=problem.kind) as picked:
    name = picked.name
print(json.dumps([result.status.name, len(result.plan.root_node.children), name, LOADED]))
"""


def _run(script: str, cwd: Path, path: Path | None = None) -> list:
    """Run ``script`` (as a file at ``path`` if given) and return its last JSON line."""
    if path is not None:
        path.write_text(script)
        argv = [sys.executable, str(path)]
    else:
        argv = [sys.executable, "-c", script]
    done = subprocess.run(
        argv, capture_output=True, text=True, cwd=cwd, timeout=300, check=True
    )
    return json.loads(done.stdout.splitlines()[-1])


def test_import_planner_alone_makes_the_engine_available() -> None:
    script = (
        "import sys, planner\n"
        "LOADED = [m for m in sys.modules if m.startswith('unified_planning')]\n"
        + KEYHUNT
        + SOLVE
    )
    status, children, picked, loaded = _run(script, ROOT)
    assert status == "SOLVED_SATISFICING"
    assert children == 1  # approach, then the sensing node
    assert picked == "anchorplan"  # chosen by the problem's kind, too
    assert loaded == []  # import planner imported no unified-planning


def test_the_engine_joins_a_factory_built_before_import_planner() -> None:
    script = (
        "from unified_planning.shortcuts import get_environment\n"
        "assert 'anchorplan' not in get_environment().factory.engines\n"
        "import planner\n"
        "LOADED = None\n" + KEYHUNT + SOLVE
    )
    status, _, picked, _ = _run(script, ROOT)
    assert (status, picked) == ("SOLVED_SATISFICING", "anchorplan")


def test_without_any_import_an_up_ini_names_the_engine(tmp_path: Path) -> None:
    (tmp_path / "up.ini").write_text(
        textwrap.dedent(
            """\
            [engine anchorplan]
            module_name = planner.up.engine
            class_name = AnchorplanEngine
            """
        )
    )
    script = "import sys\n" + KEYHUNT + SOLVE.replace(
        "print(json.dumps(", "LOADED = 'planner' in sys.modules\nprint(json.dumps("
    )
    status, _, picked, loaded = _run(script, tmp_path, tmp_path / "use_engine.py")
    assert (status, picked) == ("SOLVED_SATISFICING", "anchorplan")
    assert loaded  # the factory imported the engine module, the script did not
