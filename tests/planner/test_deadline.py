"""The time limit covers reading, grounding and translation, not only the search."""

from __future__ import annotations

import importlib
import math
import signal
import threading
import time

import pytest

from planner.deadline import DeadlineReached, check_timeout, time_limit
from planner.reading.pddl import read_problem
from planner.solve import Status, solve, solve_files

from .cases import WORLDS

# planner.solve the function shadows planner.solve the module on the package.
solve_module = importlib.import_module("planner.solve")

SUITCASE = (WORLDS / "suitcase/domain.pddl", WORLDS / "suitcase/problem.pddl")


def _stall(*args, **kwargs):
    time.sleep(60)  # work with no deadline checks of its own
    raise AssertionError("the alarm should have cut this")


def test_a_stalled_grounding_ends_at_the_time_limit(monkeypatch):
    problem = read_problem(*SUITCASE)
    monkeypatch.setattr(solve_module, "ground_lifted", _stall)
    started = time.monotonic()
    result = solve(problem, engine="pyperplan", timeout=0.5)
    assert result.status is Status.TIMEOUT
    assert "time limit" in result.message
    assert time.monotonic() - started < 30  # not the minute the stall would take


def test_reading_counts_against_the_time_limit(monkeypatch):
    monkeypatch.setattr(solve_module, "read_pair", _stall)
    result = solve_files(*SUITCASE, engine="pyperplan", timeout=0.5)
    assert result.status is Status.TIMEOUT


def test_the_clock_can_start_before_solve():
    problem = read_problem(*SUITCASE)
    result = solve(
        problem, engine="pyperplan", timeout=1.0, started=time.monotonic() - 5
    )
    assert result.status is Status.TIMEOUT


@pytest.mark.parametrize("bad", [-1, 0, math.nan, math.inf, -math.inf])
def test_solve_refuses_a_timeout_the_cli_refuses(bad):
    problem = read_problem(*SUITCASE)
    with pytest.raises(ValueError, match="timeout"):
        solve(problem, engine="pyperplan", timeout=bad)
    with pytest.raises(ValueError, match="timeout"):
        check_timeout(bad)


def test_an_outer_alarm_that_rings_later_is_restored():
    fired = []
    previous = signal.signal(signal.SIGALRM, lambda *_: fired.append(True))
    try:
        signal.setitimer(signal.ITIMER_REAL, 30)
        with pytest.raises(DeadlineReached):
            with time_limit(time.monotonic() + 0.05):
                time.sleep(5)
        left, _ = signal.getitimer(signal.ITIMER_REAL)
        assert 20 < left <= 30
        with time_limit(time.monotonic() + 60):  # the outer one rings first: left alone
            assert 20 < signal.getitimer(signal.ITIMER_REAL)[0] <= 30
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert not fired


def test_outside_the_main_thread_the_block_runs_unguarded():
    seen = []

    def body():
        with time_limit(time.monotonic() + 0.01):
            time.sleep(0.05)
            seen.append(signal.getitimer(signal.ITIMER_REAL)[0])

    thread = threading.Thread(target=body)
    thread.start()
    thread.join()
    assert seen == [0.0]


def test_an_alarm_dropped_in_a_finaliser_rings_again():
    """Python drops an exception raised in ``__del__``: the limit must still hold."""

    class SlowToDie:
        def __del__(self) -> None:
            time.sleep(0.2)  # the alarm rings in here and is dropped

    start = time.monotonic()
    with pytest.raises(DeadlineReached):
        with time_limit(time.monotonic() + 0.05):
            obj = SlowToDie()
            del obj
            while time.monotonic() - start < 3.0:
                time.sleep(0.01)
    assert time.monotonic() - start < 2.0
