"""``anchorplan run`` and ``anchorplan scenarios`` through the CLI entry point."""

import json

import pytest

from executor.cli import main


def test_scenarios_lists_one_line_each(capsys) -> None:
    from executor.scenarios import SCENARIOS

    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == list(SCENARIOS)
    library, suitcase = lines[list(SCENARIOS).index("library")], lines[0]
    assert "[--books] [--carts]" in library and "--books" not in suitcase


def test_run_json_and_trace(tmp_path, capsys) -> None:
    trace = tmp_path / "run.jsonl"
    assert (
        main(["run", "suitcase", "--seed", "1", "--json", "--trace", str(trace)]) == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["scenario"] == "suitcase" and data["seed"] == 1 and data["success"]
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert records[0]["kind"] == "plan" and records[-1]["kind"] == "outcome"


def test_run_prints_a_readable_account(capsys) -> None:
    assert main(["run", "suitcase"]) == 0
    out = capsys.readouterr().out
    assert "plan (suitcase)" in out and "gonear b" in out and "branch:" in out
    assert "success" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "nowhere"], "unknown scenario 'nowhere'"),
        (
            ["run", "suitcase", "--trace", "/nonexistent/dir/t.jsonl"],
            "no directory for --trace",
        ),
    ],
)
def test_bad_input_exits_2(argv, message, capsys) -> None:
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_a_run_that_cannot_reach_its_goal_exits_1_with_the_reason(
    monkeypatch, capsys
) -> None:
    from dataclasses import replace

    from executor.scenarios import SCENARIOS

    # From 2.5 m no label can be read: observe fails, every replan fails again.
    far = replace(
        SCENARIOS["suitcase"],
        name="far-suitcase",
        help="labels out of reach",
        standoff={"suitcase": 2.5},
        experiments=(),
    )
    monkeypatch.setitem(SCENARIOS, "far-suitcase", far)
    assert main(["run", "far-suitcase", "--json"]) == 1
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["success"] is False and data["replans"] == 3
    assert "could not measure white-label" in data["reason"]
    assert "gave up after 3 replans" in captured.err
