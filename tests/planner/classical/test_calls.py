import os
import time

import pytest

from planner.belief.factored import initial_worlds
from planner.classical.calls import (
    CallStatus,
    ClassicalPlanner,
    EngineUnavailable,
    Query,
    check_engine,
)
from planner.grounding.ground import ground
from planner.reading.pddl import read_problem

from ..cases import BENCH, WORLDS


def planner_for(domain, problem, engine="fast-downward", **kw):
    up_problem = read_problem(domain, problem)
    task = ground(up_problem)
    return ClassicalPlanner(up_problem, task, engine, **kw), task


def _alive(pid: int) -> bool:
    try:
        os.killpg(pid, 0)
    except ProcessLookupError:
        return False
    return True


def children_of(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == pid:  # process group id
                out.append(int(entry))
    return out


def test_unknown_engine_lists_the_available_ones():
    with pytest.raises(EngineUnavailable, match="available: .*pyperplan"):
        check_engine("nosuch")


def engine_processes(workdirs) -> set[int]:
    """Fast-downward processes working in one of ``workdirs`` (other sessions' do not count)."""
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    cmdline = f.read()
                cwd = os.readlink(f"/proc/{entry}/cwd")
            except OSError:
                continue
            engine = b"fast_downward" in cmdline or b"fast-downward" in cmdline
            if engine and any(cwd.startswith(w) for w in workdirs):
                out.add(int(entry))
    return out


def test_timed_out_call_leaves_no_process_behind(monkeypatch):
    # localize11's translation, with its conditional effects handed over as they are (not
    # as the cases of planner.classical.effect_cases), runs for minutes: the call is cut while the
    # translator runs, in the session unified-planning started for it (not our group).
    monkeypatch.setattr("planner.classical.effect_cases.MIN_CONDITIONS", 10**9)
    planner, task = planner_for(
        BENCH / "localize/localize11/d.pddl", BENCH / "localize/localize11/p.pddl"
    )
    world = initial_worlds(task)[0]
    started = time.monotonic()
    [result] = planner.solve([Query(world)], timeout=4)
    assert result.status is CallStatus.TIMEOUT
    assert time.monotonic() - started < 10
    pid = planner.last_pids[0]
    time.sleep(0.2)
    assert not _alive(pid) and children_of(pid) == []
    assert not engine_processes(planner.last_workdirs)
    # The killed child could not remove its work directory; the parent did.
    assert planner.last_workdirs and not any(map(os.path.exists, planner.last_workdirs))


def test_memory_limit_is_enforced_and_reported():
    planner, task = planner_for(
        WORLDS / "suitcase/domain.pddl",
        WORLDS / "suitcase/problem.pddl",
        memory_limit=16 * 1024**2,
    )
    [result] = planner.solve([Query(initial_worlds(task)[0])], timeout=30)
    assert result.status is CallStatus.ERROR
    assert "memory" in result.message.lower()


def test_calls_run_side_by_side_in_separate_directories():
    planner, task = planner_for(
        WORLDS / "coffee/domain.pddl", WORLDS / "coffee/problem.pddl"
    )
    worlds = initial_worlds(task)
    results = planner.solve([Query(w) for w in worlds], timeout=30)
    assert [r.status for r in results] == [CallStatus.SOLVED, CallStatus.SOLVED]
    labels = [[task.actions[i].label for i in r.plan] for r in results]
    assert labels[0] != labels[1]  # each world gets its own plan
    assert not os.path.exists("output.sas")
