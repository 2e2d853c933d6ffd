"""A scenario added as the README says (one folder, one line) runs from the CLI.

The crates scenario lives in ``tests/executor/scenarios/crates/`` (its record,
its world factory, its truth scorer and its PDDL) and is registered by
``tests/conftest.py`` with one line, the entry point of its record. Nothing else
names it: the CLI makes its run option, and every test that goes over the
registry (world conformance, fault knobs, truth scoring, ...) runs it too.
"""

import json
from pathlib import Path

from executor.cli import main
from executor.scenario import load
from executor.scenarios import REGISTERED, SCENARIOS
from tests.conftest import TEST_SCENARIO

FOLDER = Path(__file__).parent / "crates"


def test_it_is_registered_by_one_line_and_not_shipped() -> None:
    assert SCENARIOS["crates"] is load(TEST_SCENARIO)
    assert TEST_SCENARIO not in REGISTERED
    assert sorted(p.name for p in FOLDER.iterdir() if p.suffix in (".py", ".pddl")) == [
        "__init__.py",
        "domain.pddl",
        "problem.pddl",
        "truth.py",
        "world.py",
    ]


def test_it_runs_from_the_cli_with_a_report(tmp_path, capsys) -> None:
    html = tmp_path / "crates.html"
    assert main(["run", "crates", "--seed", "1", "--report", str(html)]) == 0
    captured = capsys.readouterr()
    assert "success:" in captured.out
    assert f"wrote {html} (ok)" in captured.err
    page = html.read_text(encoding="utf-8")
    assert "anchorplan run: crates" in page and "<svg" in page


def test_its_actions_run_through_its_action_table(capsys) -> None:
    assert main(["run", "crates", "--seed", "0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["success"] and data["steps"] >= 2
    goal = {g["atom"]: g["status"] for g in data["goal"]}
    # The crate the plan inferred marked is looked at by the domain's own
    # look-at action at the end (the action table's observe, on its crate).
    assert "sensed" in goal.values()


def test_its_own_option_is_made_by_the_cli(capsys) -> None:
    assert main(["scenarios"]) == 0
    (line,) = [
        x for x in capsys.readouterr().out.splitlines() if x.startswith("crates")
    ]
    assert line.endswith("[--marked]")
    # No crate marked contradicts the problem's oneof: an honest failure.
    assert main(["run", "crates", "--marked", "none"]) == 1
    assert "FAILED" in capsys.readouterr().out
    assert main(["run", "crates", "--marked", "sideways"]) == 2
    err = capsys.readouterr().err
    assert "marked must be one of left, right, none" in err
    assert len(err.strip().splitlines()) == 1
    assert main(["run", "suitcase", "--marked", "left"]) == 2
    assert "takes no --marked" in capsys.readouterr().err
