"""``anchorplan experiment robustness``: bad input, determinism, outputs, progress."""

import json
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from executor.cli import main
from executor.experiments.robustness.conditions import KNOBS
from executor.scenarios import SCENARIOS

SMALL = [
    "experiment",
    "robustness",
    "--scenarios",
    "coffee",
    "--seeds",
    "2",
    "--miss",
    "0.1",
]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--scenarios", "coffee,teapot"], "unknown scenario 'teapot'"),
        (["--seeds", "0"], "argument --seeds: must be in 1..10000, got 0"),
        (["--first-seed", "-1"], "argument --first-seed: must be in 0..4294967295"),
        (["--workers", "0"], "argument --workers: must be in 1..256, got 0"),
        (["--books", "0"], "argument --books: must be in 1..20, got 0"),
        (["--books", "21"], "argument --books: must be in 1..20, got 21"),
        (["--miss", "1.5"], "argument --miss: miss must be in [0, 1], got 1.5"),
        (["--detection-failure", "0", "1.0"], "detection_failure must be in [0, 1)"),
        (["--noise-scale", "-1"], "argument --noise-scale: noise_scale must be"),
        (["--out", "/no/such/dir/r.md"], "no directory for --out"),
        (["--plot", "."], "--plot '.' is a directory"),
        (["--plot", "d.gif"], "--plot: a figure is written as .png, .svg, .pdf"),
        (["--plot", "d.png/"], "--plot 'd.png/' names a folder"),
        (["--detector", "sonar"], "argument --detector: invalid choice: 'sonar'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message, capsys) -> None:
    assert main(["experiment", "robustness", *args]) == 2
    out, err = capsys.readouterr()
    assert out == "" and message in err and len(err.strip().splitlines()) == 1


def test_a_knob_the_world_does_not_apply_is_exit_2(monkeypatch, capsys) -> None:
    spec = replace(SCENARIOS["coffee"], faults=("noise_scale",))
    monkeypatch.setitem(SCENARIOS, "coffee", spec)
    assert main([*SMALL[:4], "--miss", "0.3"]) == 2
    assert "coffee: the coffee world cannot apply --miss" in capsys.readouterr().err


def test_a_scenario_without_truth_is_exit_2_naming_it(monkeypatch, capsys) -> None:
    monkeypatch.setitem(SCENARIOS, "traffic", replace(SCENARIOS["traffic"], truth=None))
    assert main(["experiment", "robustness", "--seeds", "1"]) == 2
    assert "traffic: scenario 'traffic' has no truth scorer" in capsys.readouterr().err


def test_ray_missing_says_how_to_install_it(monkeypatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    assert main([*SMALL, "--ray", "local"]) == 2
    assert 'pip install -e ".[cluster]"' in capsys.readouterr().err


def test_json_is_the_same_for_one_or_two_workers_and_outputs_are_written(
    tmp_path: Path, capsys
) -> None:
    out, plot = tmp_path / "robustness.md", tmp_path / "robustness.png"
    code = main(
        [*SMALL, "--workers", "1", "--json", "--out", str(out), "--plot", str(plot)]
    )
    one = capsys.readouterr()
    assert main([*SMALL, "--workers", "2", "--json"]) == code
    two = capsys.readouterr()
    assert one.out == two.out
    assert "robustness runs" not in one.err + two.err  # no bar off a terminal
    data = json.loads(one.out)
    assert list(data) == ["runs", "summary"]
    assert [(r["scenario"], r["seed"]) for r in data["runs"]] == [
        ("coffee", 0),
        ("coffee", 1),
    ]
    (entry,) = data["summary"]
    keys = list(entry)
    assert keys[: 1 + len(KNOBS)] == ["scenario", *KNOBS]
    assert keys[1 + len(KNOBS) : 9 + len(KNOBS)] == [
        "runs",
        "true_success",
        "false_success",
        "honest_failure",
        "dishonest_failures",
        "false_claims",
        "errors",
        "mv_operations",
    ]
    assert entry["runs"] == 2 and entry["miss"] == 0.1
    bad = ("false_success", "false_claims", "dishonest_failures", "errors")
    assert code == (1 if any(entry[k] for k in bad) else 0)
    for row in data["runs"]:
        assert {"false_claims", "denied", "disturbances"} <= set(row)
    assert "seconds" not in one.out
    text = out.read_text()
    assert "# Robustness sweep" in text and "anchorplan experiment robustness" in text
    assert "| coffee | miss 0.1 | 2 |" in text
    assert "## False claims" in text and "## Dishonest failures" in text
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_detector_asked_for_runs_every_world_and_replays(
    tmp_path: Path, capsys
) -> None:
    out = tmp_path / "robustness.md"
    args = [*SMALL[:5], "1", *SMALL[6:], "--detector", "pixels", "--workers", "1"]
    main([*args, "--json", "--out", str(out)])
    (row,) = json.loads(capsys.readouterr().out)["runs"]
    assert row["options"] == {"detector": "pixels"}
    text = out.read_text()
    assert "The camera detector: `pixels`." in text
    assert "--detector pixels --workers 1" in text  # the command that made it
