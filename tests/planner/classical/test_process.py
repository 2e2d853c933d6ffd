"""Supervised children: values, failures, deadlines and cleanup, without any planner."""

from __future__ import annotations

import os
import time

import pytest

from planner.classical.process import Ended, Supervisor, descendants


def _work(job):
    kind, arg = job
    if kind == "value":
        return arg * 2
    if kind == "raise":
        raise RuntimeError(f"bad job {arg}")
    if kind == "memory":
        return bytearray(arg)
    if kind == "exit":
        os._exit(3)
    if kind == "sleep":
        if os.fork() == 0:  # a grandchild that would outlive a plain kill
            time.sleep(arg)
            os._exit(0)
        time.sleep(arg)
        return "woke"
    raise AssertionError(kind)


def _run(jobs, timeout=10.0, memory=1 << 30, on_end=None):
    supervisor = Supervisor(memory, parallel=2)
    ended = []

    def record(job, outcome, pending):
        ended.append((job, outcome))
        if on_end is not None:
            on_end(job, outcome, pending)

    supervisor.run(list(jobs), _work, timeout, record)
    return supervisor, dict(ended)


def test_each_job_reports_how_its_child_ended():
    jobs = [("value", 21), ("raise", 7), ("memory", 1 << 31), ("exit", 0)]
    supervisor, ended = _run(jobs, memory=256 * 1024**2)
    assert ended[("value", 21)].ended is Ended.RETURNED
    assert ended[("value", 21)].value == 42
    assert ended[("raise", 7)].ended is Ended.RAISED
    assert ended[("raise", 7)].message == "RuntimeError: bad job 7"
    assert ended[("memory", 1 << 31)].ended is Ended.MEMORY
    assert ended[("exit", 0)].ended is Ended.DIED
    assert supervisor.started == 4
    assert not any(map(os.path.exists, supervisor.last_workdirs))


def test_a_child_past_its_deadline_is_killed_with_its_descendants():
    started = time.monotonic()
    supervisor, ended = _run([("sleep", 30)], timeout=1.0)
    assert ended[("sleep", 30)].ended is Ended.TIMEOUT
    assert time.monotonic() - started < 10
    [pid] = supervisor.last_pids
    time.sleep(0.2)
    assert not descendants(pid)
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_on_end_may_rewrite_the_jobs_not_yet_started():
    def drop_the_rest(job, outcome, pending):
        pending[:] = [j for j in pending if j[1] < 3]

    supervisor = Supervisor(1 << 30, parallel=1)
    seen = []
    jobs = [("value", i) for i in range(6)]

    def on_end(job, outcome, pending):
        seen.append(outcome.value)
        drop_the_rest(job, outcome, pending)

    supervisor.run(jobs, _work, 10.0, on_end)
    assert seen == [0, 2, 4]
    assert jobs == []


def test_memory_limit_must_be_positive():
    with pytest.raises(ValueError, match="memory"):
        Supervisor(0)
