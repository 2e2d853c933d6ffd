"""The README is the contract: its commands are the ones CI runs, its example runs."""

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def section(title: str) -> str:
    return README.split(f"## {title}", 1)[1].split("\n## ", 1)[0]


def commands(title: str) -> list[str]:
    blocks = re.findall(r"```sh\n(.*?)```", section(title), re.S)
    return [line for block in blocks for line in block.splitlines() if line.strip()]


def test_exactly_one_install_run_and_test_command():
    assert len(commands("Install")) == 1
    assert commands("Run the main job") == ["anchorplan run suitcase"]
    assert len(commands("Run the tests")) == 1


def test_ci_runs_the_readmes_install_and_test_commands():
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands("Install")[0] in ci
    assert commands("Run the tests")[0] in ci


def test_ci_runs_mypy_and_the_test_command_runs_every_doctest():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert "mypy" in ci
    pyproject = (ROOT / "pyproject.toml").read_text()
    pytest_config = pyproject.split("[tool.pytest.ini_options]")[1].split("\n[", 1)[0]
    assert re.search(r'^addopts = ".*--doctest-modules', pytest_config, re.M)
    [paths] = re.findall(r"^testpaths = \[(.*)\]", pytest_config, re.M)
    packages = {"tests", "planner", "anchoring", "worlds", "executor"}
    assert {p.strip(' "') for p in paths.split(",")} == packages


def test_python_example_runs(capsys):
    [example] = re.findall(r"```python\n(.*?)```", section("Python API"), re.S)
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(example, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    assert "smell" in capsys.readouterr().out


def test_the_suitcase_plan_is_told_in_the_order_the_planner_makes_it():
    import planner
    from planner.plan import ActionNode, SenseNode

    folder = ROOT / "worlds" / "suitcase"
    problem = planner.read_problem(folder / "domain.pddl", folder / "problem.pddl")
    plan = planner.solve(problem).plan
    assert isinstance(plan, ActionNode) and isinstance(plan.next, SenseNode)
    otherwise = dict(plan.next.branches)[(False,)]
    assert isinstance(otherwise, ActionNode)
    first, second = (n.action.split()[1].upper() for n in (plan, otherwise))
    told = (
        f'"go near {first}, look for the white label; if there is none, go near '
        f'{second}"'
    )
    assert told in " ".join(section("Run the main job").split())
