"""The catalogue of bad input: every command refuses it at once, in one line, with its code.

Each case is an ``anchorplan`` command line, the exit code it must end with, and what its
one line on stderr must name (the flag or the file). Cases run in-process through
``executor.cli.main``: a case must be refused before anything is simulated or swept (the
run and the sweep are replaced by a failure for these tests), with no traceback and in a
time generous for a loaded machine. ``{d}`` in a case is a folder of bad files made once
(:func:`inputs`); ``{s}`` the suitcase scenario's PDDL folder. The interruption cases, which
need a process of their own, are at the end.
"""

import argparse
import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import executor.commands.run as run_command
import executor.experiments.robustness.sweep as sweep
from executor.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
SUITCASE = ROOT / "worlds" / "suitcase"

#: Seconds a case may take on a loaded machine (they take well under one idle).
BOUND = 20.0

#: The start of a ``validate`` command line on the suitcase problem.
V = "validate {s}/domain.pddl {s}/problem.pddl"

#: argv (``{d}``: the bad files, ``{s}``: the suitcase PDDL) -> (exit code, what the
#: one line names).
CASES: dict[str, tuple[str, int, str]] = {
    # run: sizes and knobs, checked as the command line is read
    "carts-0": ("run library --carts 0", 2, "--carts"),
    "carts-huge": ("run library --carts 1000000", 2, "--carts"),
    "carts-float": ("run library --carts 1e3", 2, "--carts"),
    "books-21": ("run library --books 21", 2, "--books"),
    "false-positives-huge": ("run suitcase --false-positives 1e9", 2, "--false-positives"),
    "noise-scale-huge": ("run coffee --noise-scale 1e300", 2, "--noise-scale"),
    "noise-scale-nan": ("run suitcase --noise-scale nan", 2, "--noise-scale"),
    "miss-negative": ("run suitcase --miss -0.1", 2, "--miss"),
    "detection-failure-1": ("run traffic --detection-failure 1", 2, "--detection-failure"),
    "confusion-2": ("run suitcase --confusion 2", 2, "--confusion"),
    "disturb-unknown": ("run suitcase --disturb fire", 2, "--disturb"),
    "disturb-rate-alone": ("run suitcase --disturb-rate 2", 2, "--disturb-rate"),
    "disturb-rate-huge": ("run suitcase --disturb move --disturb-rate 1e9", 2, "--disturb-rate"),
    "seed-negative": ("run suitcase --seed -1", 2, "--seed"),
    "seed-word": ("run suitcase --seed abc", 2, "--seed"),
    "seed-5000-digits": ("run suitcase --seed " + "9" * 5000, 2, "--seed"),
    "variant-unknown": ("run suitcase --variant x", 2, "--variant"),
    "mode-unknown": ("run suitcase --mode x", 2, "--mode"),
    "option-untaken": ("run suitcase --books 3", 2, "--books"),
    "variant-untaken": ("run coffee --variant seed", 2, "--variant"),
    "scenario-unknown": ("run nowhere", 2, "nowhere"),
    "scenario-missing": ("run", 2, "SCENARIO"),
    "scenario-escape": ("run \x1b[31mred", 2, "'\\x1b[31mred'"),
    "flag-unknown": ("run suitcase --nosuch", 2, "--nosuch"),
    # run: outputs, checked before the run (as root too)
    "report-proc": ("run suitcase --report /proc/x.html", 2, "--report '/proc/x.html'"),
    "report-dev-null": ("run suitcase --report /dev/null", 2, "--report '/dev/null'"),
    "report-dev-full": ("run suitcase --report /dev/full", 2, "--report '/dev/full'"),
    "report-folder": ("run suitcase --report {d}", 2, "--report"),
    "report-folder-slash": ("run suitcase --report {d}/new/", 2, "--report"),
    "report-symlink": ("run suitcase --report {d}/link.html", 2, "symbolic link"),
    "report-no-folder": ("run suitcase --report {d}/no/r.html", 2, "no directory"),
    "report-empty": ("run suitcase --report=", 2, "--report"),
    "mcap-proc": ("run suitcase --mcap /proc/x.mcap", 2, "--mcap '/proc/x.mcap'"),
    "mcap-fifo": ("run suitcase --mcap {d}/fifo", 2, "--mcap"),
    "trace-proc": ("run suitcase --trace /proc/x.jsonl", 2, "--trace '/proc/x.jsonl'"),
    "trace-dev-full": ("run suitcase --trace /dev/full", 2, "--trace '/dev/full'"),
    "trace-folder": ("run suitcase --trace {d}", 2, "--trace"),
    "trace-symlink": ("run suitcase --trace {d}/link.html", 2, "symbolic link"),
    # plan: limits, files
    "timeout-1e19": ("plan --timeout 1e19", 2, "--timeout"),
    "timeout-1e308": ("plan --timeout 1e308", 2, "--timeout"),
    "timeout-1e400": ("plan --timeout 1e400", 2, "got 1e400"),
    "timeout-0": ("plan --timeout 0", 2, "--timeout"),
    "timeout-nan": ("plan --timeout nan", 2, "--timeout"),
    "timeout-inf": ("plan --timeout inf", 2, "--timeout"),
    "engine-unknown": ("plan --engine nosuch", 2, "--engine"),
    "format-unknown": ("plan --format x", 2, "--format"),
    "one-file": ("plan {s}/domain.pddl", 2, "DOMAIN and PROBLEM"),
    "dev-zero": ("plan /dev/zero /dev/zero --timeout 2", 2, "/dev/zero"),
    "binary-problem": ("plan {s}/domain.pddl {d}/random.bin", 2, "random.bin"),
    "latin-1": ("plan {s}/domain.pddl {d}/latin1.pddl", 2, "latin1.pddl"),
    "no-file": ("plan {d}/none.pddl {s}/problem.pddl", 2, "none.pddl"),
    "folder-as-file": ("plan {d} {d}", 2, "Is a directory"),
    "empty-domain": ("plan {d}/empty.pddl {s}/problem.pddl", 2, "empty.pddl"),
    "deep-precondition": ("plan {d}/deep-domain.pddl {s}/problem.pddl", 2, "than 48"),
    "deep-goal": ("plan {s}/domain.pddl {d}/deep-goal.pddl", 2, "deep-goal.pddl"),
    "unicode-name": ("plan {s}/domain.pddl {d}/unicode.pddl", 2, "'café'"),
    "pipe-no-writer": ("plan {s}/domain.pddl {d}/fifo --timeout 1", 4, "timeout"),
    "newline-in-path": ("plan {d}/no\nfile.pddl {s}/problem.pddl", 2, "no\\nfile.pddl"),
    "other-domain-unreadable": (
        "plan {d}/coffee-domain.pddl {s}/problem.pddl",
        2,
        "the problem is for domain 'suitcase', the domain file defines 'coffee'",
    ),
    "name-not-utf-8": ("plan {d}/\udcff.pddl {s}/problem.pddl", 2, "\\udcff.pddl"),
    "dangling-link": ("plan {d}/dangling.pddl {s}/problem.pddl", 2, "dangling.pddl"),
    # validate: plans
    "plan-deep-json": (f"{V} {{d}}/deep.json", 2, "deep.json"),
    "plan-deep-lisp": (f"{V} {{d}}/deep.lisp", 2, "deep.lisp"),
    "plan-open-json": (f"{V} {{d}}/open.json", 2, "not JSON"),
    "plan-open-lisp": (f"{V} {{d}}/open.lisp", 2, "never closed"),
    "plan-dev-zero": (f"{V} /dev/zero", 2, "/dev/zero"),
    "plan-binary": (f"{V} {{d}}/random.bin", 2, "random.bin"),
    "plan-missing": (f"{V} {{d}}/none.json", 2, "none.json"),
    "max-worlds-0": (f"{V} {{d}}/deep.json --max-worlds 0", 2, "--max-worlds"),
    "plan-pipe-no-writer": (f"{V} {{d}}/fifo --timeout 1", 4, "timeout"),
    "validate-timeout-nan": (f"{V} {{d}}/deep.json --timeout nan", 2, "--timeout"),
    "plan-folder": (f"{V} {{d}}", 2, "Is a directory"),
    # bench
    "bench-timeout-0": ("bench planner --timeout 0", 2, "--timeout"),
    "bench-timeout-nan": ("bench planner --timeout nan", 2, "--timeout"),
    "bench-engine": ("bench planner --engine x", 2, "--engine"),
    "bench-dir": ("bench planner --dir {d}/none", 2, "--dir"),
    "bench-only-nothing": (
        "bench planner --dir {d} --no-shipped --only nothing/*",
        2,
        "--only",
    ),
    "bench-index-binary": ("bench planner --dir {d}/binary-index --all", 2, "INDEX.md"),
    "bench-nothing": ("bench planner --dir {d} --no-shipped --all", 2, "--no-shipped"),
    "bench-huge-image": ("bench perception --width 1000000 --height 1000000", 2, "--width"),
    "bench-no-image": ("bench perception --height 0", 2, "--height"),
    "bench-objects": ("bench perception --objects 0", 2, "--objects"),
    "bench-sizes": ("bench anchoring --sizes 10 100000000", 2, "--sizes"),
    "bench-repeats": ("bench anchoring --repeats 0", 2, "--repeats"),
    "bench-boxes": ("bench executor --boxes 1", 2, "--boxes"),
    "bench-relations-repeats": ("bench relations --repeats 0", 2, "--repeats"),
    "bench-relations-seed": ("bench relations --seed -1", 2, "--seed"),
    "bench-unknown": ("bench nosuch", 2, "nosuch"),
    "bench-target-missing": ("bench --json", 2, "--json is no option"),
    "bench-detector-empty-name": ("bench detector --worlds suitcase,", 2, "--worlds"),
    "bench-detector-world": ("bench detector --worlds teapot", 2, "teapot"),
    "bench-detector-seeds-past-last": (
        "bench detector --first-seed 4294967295 --seeds 2",
        2,
        "--first-seed",
    ),
    "bench-relations-float": ("bench relations --repeats 1e9", 2, "--repeats"),
    # experiment robustness
    "sweep-seeds-huge": ("experiment robustness --seeds 1000000000000", 2, "--seeds"),
    "sweep-seeds-past-last": (
        "experiment robustness --first-seed 4294967295 --seeds 2",
        2,
        "--first-seed",
    ),
    "sweep-too-many-runs": (
        "experiment robustness --seeds 10000 --miss 0 0.1 0.2 0.3 0.4 0.5 "
        "--noise-scale 1 2 3 4 5",
        2,
        "runs",
    ),
    "sweep-workers-0": ("experiment robustness --workers 0", 2, "--workers"),
    "sweep-knob": ("experiment robustness --false-positives 1e9", 2, "--false-positives"),
    "sweep-scenario": ("experiment robustness --scenarios teapot", 2, "teapot"),
    "sweep-out-proc": ("experiment robustness --out /proc/x.md", 2, "--out '/proc/x.md'"),
    "sweep-plot-proc": ("experiment robustness --plot /proc/x.png", 2, "--plot '/proc/x.png'"),
    "sweep-plot-gif": ("experiment robustness --plot {d}/x.gif", 2, "--plot"),
    # other experiments
    "nose-too-few": ("experiment nose --worlds 1 --per-world 2", 2, "--per-world"),
    "nose-per-world": ("experiment nose --per-world 1", 2, "--per-world"),
    "nose-out-proc": ("experiment nose --out /proc/x.json", 2, "--out '/proc/x.json'"),
    "nose-scale-0": ("experiment nose --noise-scales 0", 2, "--noise-scales"),
    "variance-plot-proc": ("experiment variance --plot /proc/x.png", 2, "--plot '/proc/x.png'"),
    "variance-runs": ("experiment variance --runs 1", 2, "--runs"),
    "variance-confidence": ("experiment variance --confidence 1", 2, "--confidence"),
    "variance-var": ("experiment variance --eye-in-hand-var 1 1 0", 2, "--eye-in-hand-var"),
    "report-seeds": ("experiment report --seeds 0", 2, "--seeds"),
    "report-out-null": ("experiment report --out /dev/null", 2, "--out '/dev/null'"),
    "report-html-proc": ("experiment report --html /proc/x.html", 2, "--html"),
    "report-only": ("experiment report --only nosuch", 2, "nosuch"),
    "report-same-file": ("experiment report --out {d}/r.x --html {d}/r.x", 2, "--html"),
    "run-same-file": ("run suitcase --report {d}/r.x --mcap {d}/r.x", 2, "--mcap"),
    "sweep-same-file": ("experiment robustness --out {d}/r.png --plot {d}/r.png", 2, "--plot"),
    "sweep-empty-name": ("experiment robustness --scenarios suitcase,", 2, "--scenarios"),
    "experiment-unknown": ("experiment nosuch", 2, "nosuch"),
    "detector-model-proc": ("experiment detector --model /proc/x.json", 2, "--model"),
    "detector-model-null": ("experiment detector --model /dev/null", 2, "--model"),
    "detector-model-link": ("experiment detector --model {d}/link.html", 2, "--model"),
    "detector-calibration-full": (
        "experiment detector --calibration /dev/full",
        2,
        "--calibration",
    ),
    "detector-same-file": (
        "experiment detector --model {d}/m.json --calibration {d}/m.json",
        2,
        "--calibration",
    ),
    "detector-keep-no-model": (
        "experiment detector --keep-model --model {d}/none.json",
        2,
        "none.json",
    ),
    "detector-empty-world": ("experiment detector --worlds ,", 2, "--worlds"),
    "sweep-rate-alone": ("experiment robustness --disturb-rate 2", 2, "--disturb-rate"),
    "nose-units": ("experiment nose --worlds 2 --noise-scales 1", 2, "--worlds"),
    "nose-scales-twice": ("experiment nose --noise-scales 1 1", 2, "--noise-scales"),
    "variance-epsilon-nan": ("experiment variance --epsilon nan", 2, "--epsilon"),
    "variance-plot-folder": ("experiment variance --plot {d}", 2, "--plot"),
    "trace-fifo-no-reader": ("run suitcase --trace {d}/fifo", 2, "no process reads"),
    "report-newline": ("run suitcase --report {d}/no\ndir/r.html", 2, "no\\ndir"),
    # the command itself
    "command-unknown": ("nosuch", 2, "nosuch"),
    "command-missing": ("", 2, "COMMAND"),
    "command-missing-flag": ("--bogus", 2, "--bogus is no option"),
    "scenarios-extra": ("scenarios extra", 2, "extra"),
    "scenarios-empty-word": ("scenarios ", 2, "arguments: ''"),
}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """Make the bad files the cases name, once."""
    d = tmp_path_factory.mktemp("bad")
    domain = (SUITCASE / "domain.pddl").read_text()
    problem = (SUITCASE / "problem.pddl").read_text()
    deep = "(and " * 5000 + "(near ?x)" + ")" * 5000
    (d / "deep-domain.pddl").write_text(
        domain.replace(":precondition (near ?x)", f":precondition {deep}")
    )
    goal = "(exists (?x - suitcase) (and (small ?x) (near ?x)))"
    head = problem[: problem.index("(:goal")]
    (d / "deep-goal.pddl").write_text(
        f"{head}(:goal {'(and ' * 5000}{goal}{')' * 5000}))\n"
    )
    (d / "unicode.pddl").write_text(problem.replace(" c ", " café ", 1))
    (d / "coffee-domain.pddl").write_text((ROOT / "worlds/coffee/domain.pddl").read_text())
    (d / "dangling.pddl").symlink_to(d / "nowhere.pddl")
    (d / "latin1.pddl").write_bytes(problem.replace(" c ", " caf\xe9 ", 1).encode("latin-1"))
    (d / "empty.pddl").write_text("; nothing\n")
    (d / "random.bin").write_bytes(bytes(range(256)) * 64)
    (d / "deep.json").write_text("[" * 5000 + "]" * 5000)
    (d / "deep.lisp").write_text("(" * 5000 + ")" * 5000)
    (d / "open.json").write_text("[" * 5000)
    (d / "open.lisp").write_text("((gonear b) (:success)")
    (d / "INDEX.md").write_text("| domain | instance | domain file | problem file |\n")
    (d / "binary-index").mkdir()
    (d / "binary-index" / "INDEX.md").write_bytes(b"\xff\xfe| a | b |")
    (d / "target.html").write_text("kept")
    (d / "link.html").symlink_to(d / "target.html")
    os.mkfifo(d / "fifo")
    return d


@pytest.fixture
def nothing_runs(monkeypatch):
    """Make a run or a sweep that starts fail the test: every case is refused before."""

    def started(*_, **__):
        raise AssertionError("the run started: the case was not refused up front")

    monkeypatch.setattr(run_command, "_run", started)
    monkeypatch.setattr(sweep, "run_tasks", started)


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_line_and_its_exit_code(
    name, inputs, nothing_runs, capsys
) -> None:
    text, code, named = CASES[name]
    argv = text.format(d=inputs, s=SUITCASE).split(" ") if text else []
    start = time.monotonic()
    assert main(argv) == code
    elapsed = time.monotonic() - start
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("anchorplan") and named in err, err
    assert elapsed < BOUND
    assert (inputs / "target.html").read_text() == "kept"  # a link's target is kept


class Unwritable:
    """A stdout that takes nothing: a full disk, or a pipe whose reader left."""

    def __init__(self, error: OSError) -> None:
        self.error = error

    def write(self, text: str) -> int:
        raise self.error

    def flush(self) -> None:
        pass


@pytest.mark.parametrize(
    ("error", "code", "said"),
    [
        (OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), 2, "No space left"),
        (BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE)), 141, ""),
    ],
)
def test_an_output_that_cannot_be_written_is_one_line(
    error, code, said, monkeypatch, capsys
) -> None:
    monkeypatch.setattr(sys, "stdout", Unwritable(error))
    assert main(["scenarios"]) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if said:
        assert err.startswith(f"anchorplan: error: cannot write the output: {said}")
        assert len(err.splitlines()) == 1
    else:
        assert err == ""


def test_the_pybullet_banner_stays_off_stderr() -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import worlds.world, pybullet"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert done.stderr == ""


def _sweep(tmp_path: Path) -> subprocess.Popen:
    """Start a sweep of 2 workers, each run long enough to be interrupted in."""
    command = [
        sys.executable,
        "-m",
        "executor.cli",
        "experiment",
        "robustness",
        "--scenarios",
        "library",
        "--books",
        "20",
        "--seeds",
        "4",
        "--workers",
        "2",
        "--out",
        str(tmp_path / "r.md"),
    ]
    return subprocess.Popen(
        command,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own group: the test's signals reach it alone
    )


def _processes() -> dict[int, tuple[int, str]]:
    """Return pid -> (parent pid, state) of every process."""
    found = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                fields = Path(f"/proc/{name}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            found[int(name)] = (int(fields[1]), fields[0])
    return found


def _descendants(pid: int) -> set[int]:
    """Return every process below ``pid`` (workers, tracker, engine processes)."""
    table = _processes()
    found: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {p for p, (parent, _) in table.items() if parent in frontier} - found
        found |= frontier
    return found


def _alive(pids: set[int]) -> set[int]:
    table = _processes()
    return {p for p in pids if p in table and table[p][1] != "Z"}


@pytest.mark.slow
@pytest.mark.parametrize(
    ("signals", "code", "said"),
    [
        ([signal.SIGINT], 130, "interrupted after"),
        ([signal.SIGINT, signal.SIGINT], 130, "interrupted after"),
        ([signal.SIGTERM], 143, "terminated after"),
    ],
)
def test_an_interrupted_sweep_stops_at_once_and_leaves_nothing(
    tmp_path, signals, code, said
) -> None:
    process = _sweep(tmp_path)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(_descendants(process.pid)) < 3:
        time.sleep(0.2)  # two workers and the resource tracker
    time.sleep(5.0)  # the workers are in their first run
    below = _descendants(process.pid)
    sent = time.monotonic()
    for signum in signals:
        os.kill(process.pid, signum)
        time.sleep(0.1)
    _, err = process.communicate(timeout=60)
    stopped = time.monotonic() - sent
    assert process.returncode == code, err
    assert said in err and "no report written" in err and "Traceback" not in err
    assert not (tmp_path / "r.md").exists()
    time.sleep(0.5)
    assert len(below) >= 3 and _alive(below) == set()  # no worker, tracker, engine
    assert stopped < 30  # generous under load; a run of 20 books takes minutes


def _parsers(parser: argparse.ArgumentParser, prog: str = "anchorplan"):
    """Yield (prog, parser) for the parser and every sub-command's, depth first."""
    yield prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, f"{prog} {name}")


def test_every_number_flag_is_bounded_and_its_help_says_so() -> None:
    unbounded, unsaid = [], []
    for prog, parser in _parsers(build_parser()):
        for action in parser._actions:
            if action.type in (int, float):
                unbounded.append(f"{prog} {action.option_strings}")
            bounds = getattr(action.type, "bounds", None)
            if bounds is not None and bounds() not in (action.help or ""):
                unsaid.append(f"{prog} {action.option_strings}")
    assert unbounded == [] and unsaid == []


def test_every_help_ends_with_the_exit_codes(capsys) -> None:
    for prog, _ in _parsers(build_parser()):
        assert main([*prog.split()[1:], "--help"]) == 0
        out = capsys.readouterr().out
        if prog.count(" ") <= 1:  # the command and its sub-commands
            assert "exit codes: 0 success" in out, prog


@pytest.mark.parametrize(
    ("name", "options", "said"),
    [
        ("library", {"carts": 11}, "carts must be in 1..10, got 11"),
        ("library", {"books": 0}, "books must be in 1..20, got 0"),
        ("suitcase", {"variant": "x"}, "variant must be one of default, seed"),
        ("suitcase", {"books": 3}, "this scenario takes no --books"),
    ],
)
def test_the_python_api_refuses_the_same_options(name, options, said) -> None:
    from executor.errors import SetupError
    from executor.runner import world_params
    from executor.scenarios import scenario

    with pytest.raises(SetupError, match=said):
        world_params(scenario(name), options)


#: Modules that take seconds to import on a loaded machine: no refusal waits for them.
HEAVY = ("scipy", "sklearn", "pybullet", "networkx", "matplotlib")

#: Prints the first case (name -> argv, in order) after which a heavy module is loaded.
_LOADS = """
import contextlib, io, json, sys
from executor.cli import main
for name, argv in json.loads(sys.argv[1]).items():
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        main(argv)
    loaded = [m for m in json.loads(sys.argv[2]) if m in sys.modules]
    if loaded:
        print(name, loaded)
        break
"""


def test_no_refusal_imports_a_heavy_module(inputs) -> None:
    argvs = {
        name: text.format(d=inputs, s=SUITCASE).split(" ") if text else []
        for name, (text, _, _) in CASES.items()
    }
    done = subprocess.run(
        [sys.executable, "-c", _LOADS, json.dumps(argvs), json.dumps(HEAVY)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        check=True,
    )
    assert done.stdout == "", done.stdout  # the case named, and what it loaded
