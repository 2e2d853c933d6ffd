"""The worker pool: results in order, crashes as rows, interruptions stop it at once."""

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from executor.workers import WorkerStopped, run_pool


def crash_on_three(x: int) -> int:
    if x == 3:
        os._exit(3)
    return x * 10


def died(item: int, why: str) -> str:
    return f"{item}: {why}"


def gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    # A zombie of ours is gone too (reaped by join); anything else still runs.
    with open(f"/proc/{pid}/stat") as stat:
        return stat.read().split()[2] == "Z"


def test_results_come_back_in_item_order_and_a_crash_is_that_items_row() -> None:
    done: list[None] = []
    results = run_pool(
        crash_on_three, [1, 3, 2, 4], 2, died=died, done=lambda: done.append(None)
    )
    assert results == [10, "3: its worker died (exit 3)", 20, 40]
    assert len(done) == 4


def test_a_worker_stopped_by_sigterm_from_outside_interrupts_the_sweep() -> None:
    with pytest.raises(WorkerStopped) as stopped:
        run_pool(signal.raise_signal, [signal.SIGTERM], 1, died=died)
    assert stopped.value.exit_code == 143
    assert "SIGTERM" in str(stopped.value)


def workers() -> list[int]:
    """Return the pids of this process's spawned workers (not its resource tracker)."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat") as stat:
                parent = int(stat.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{name}/cmdline", "rb") as cmdline:
                spawned = b"spawn_main" in cmdline.read()
        except (OSError, ValueError, IndexError):
            continue
        if parent == os.getpid() and spawned:
            found.append(int(name))
    return found


def mark_and_sleep(path: str) -> None:
    Path(path).touch()
    time.sleep(180)


def test_ctrl_c_stops_every_worker_at_once(tmp_path) -> None:
    marks = [str(tmp_path / f"{i}") for i in range(3)]
    seen: list[int] = []
    interrupted: list[float] = []

    def interrupt() -> None:
        # A bound, not a timing: spawning on a loaded machine can take minutes.
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline and sum(map(os.path.exists, marks)) < 2:
            time.sleep(0.05)  # until both workers are in their 180 s item
        seen[:] = workers()
        interrupted.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    thread = threading.Thread(target=interrupt)
    thread.start()
    with pytest.raises(KeyboardInterrupt):
        run_pool(mark_and_sleep, marks, 2, died=died)
    stopped = time.monotonic() - interrupted[0]
    thread.join()
    assert len(seen) == 2 and all(gone(pid) for pid in seen)
    assert workers() == []
    assert stopped < 90  # generous under load; the items would take 180 s
