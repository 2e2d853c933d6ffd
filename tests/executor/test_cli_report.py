"""``anchorplan run --report/--mcap``: written after the run, failed or interrupted."""

import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest
from mcap.reader import make_reader

from executor.cli import main
from executor.scenarios import SCENARIOS

ROOT = Path(__file__).resolve().parents[2]


def test_report_and_recording_are_written(tmp_path, capsys) -> None:
    html, mcap = tmp_path / "run.html", tmp_path / "run.mcap"
    argv = ["run", "suitcase", "--json", "--report", str(html), "--mcap", str(mcap)]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert captured.out.count("\n") == 1  # --json output, with outputs too: one object
    assert f"wrote {html} (ok)" in captured.err
    assert 'class="status-ok"' in html.read_text(encoding="utf-8")
    umask = os.umask(0)
    os.umask(umask)
    assert html.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600
    with open(mcap, "rb") as stream:
        assert make_reader(stream).get_summary() is not None


@pytest.mark.parametrize("option", ["--report", "--mcap"])
def test_an_unwritable_path_is_refused_before_the_run(option, tmp_path, capsys):
    started = time.perf_counter()
    assert main(["run", "suitcase", option, "/nonexistent/dir/out"]) == 2
    err = capsys.readouterr().err
    assert f"no directory for {option} '/nonexistent/dir/out'" in err
    assert main(["run", "suitcase", option, str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert time.perf_counter() - started < 30  # no world was built (loose bound)


def test_a_failed_run_still_writes_its_report(monkeypatch, tmp_path, capsys):
    far = replace(
        SCENARIOS["suitcase"],
        name="far-suitcase",
        help="labels out of reach",
        standoff={"suitcase": 2.5},
        experiments=(),
    )
    monkeypatch.setitem(SCENARIOS, "far-suitcase", far)
    html = tmp_path / "failed.html"
    assert main(["run", "far-suitcase", "--report", str(html)]) == 1
    page = html.read_text(encoding="utf-8")
    assert 'class="status-failed"' in page
    assert "could not measure white-label" in page
    assert "node sense taken failed" in page
    assert "(failed)" in capsys.readouterr().err


def test_an_interrupted_run_leaves_a_report_of_what_happened(tmp_path) -> None:
    html = tmp_path / "interrupted.html"
    command = [
        sys.executable,
        "-m",
        "executor.cli",
        "run",
        "library",
        "--books",
        "20",
        "--report",
        str(html),
        "--trace",
        str(tmp_path / "t.jsonl"),
    ]
    process = subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    trace = tmp_path / "t.jsonl"
    # Bounds, not timings: a loaded machine may take minutes to reach step 3.
    deadline = time.monotonic() + 900
    while process.poll() is None and (
        not trace.exists() or trace.read_text().count('"kind": "step"') < 3
    ):
        assert time.monotonic() < deadline, "the run never reached its third step"
        time.sleep(0.2)
    assert process.poll() is None, "the run ended before it could be interrupted"
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=900)
    assert process.returncode == 130, err
    page = html.read_text(encoding="utf-8")
    assert page.endswith("</html>") and 'class="status-interrupted"' in page
    assert "take-from-cart book1" in page
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".interrupted")]


def test_experiment_report_html_beside_its_markdown(tmp_path, capsys) -> None:
    out, html = tmp_path / "e.md", tmp_path / "e.html"
    argv = ["experiment", "report", "--only", "variance", "--out", str(out)]
    assert main([*argv, "--html", str(html)]) == 0
    captured = capsys.readouterr()
    assert f"wrote {html}" in captured.err
    page = html.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and "<table>" in page
    assert "<h2>Variance of the relative anchor" in page
    assert 'id="figure-variance"><svg' in page and "<script" not in page
    assert "--html" in out.read_text(encoding="utf-8")  # the command line, as run


def test_experiment_report_refuses_an_unwritable_html(capsys) -> None:
    assert main(["experiment", "report", "--html", "/nonexistent/d/e.html"]) == 2
    assert "no directory for --html" in capsys.readouterr().err


def test_experiment_report_runs_the_seeds_and_detector_it_is_given(tmp_path) -> None:
    out = tmp_path / "e.md"
    # Seeds 12 and 13 put the label on b and on c: the claim can be met.
    argv = ["experiment", "report", "--only", "suitcase", "--seeds", "2"]
    argv += ["--first-seed", "12", "--detector", "pixels", "--out", str(out)]
    assert main(argv) == 0
    text = out.read_text(encoding="utf-8")
    assert "--seeds 2 --first-seed 12 --detector pixels" in text  # as run
    assert "the `pixels` detector in every scenario world" in text
    assert "2 world seeds (12, 13)" in text
    assert "| 12 | b |" in text and "| 13 | c |" in text


def test_experiment_report_refuses_an_unknown_detector(capsys) -> None:
    assert main(["experiment", "report", "--detector", "ids"]) == 2
    assert "--detector" in capsys.readouterr().err
