"""Local worker processes that stop at once when the parent is interrupted.

The robustness sweep's local workers (:mod:`executor.experiments.robustness.sweep`).

:func:`run_pool` runs a function over items in ``workers`` spawned processes
(``spawn``: a child never inherits a parent's pybullet client or planner
state), one item at a time per worker over a pipe, and returns the results in
item order. A worker that dies on its own (a crash, the OOM killer) gives that
item's result through ``died`` and is replaced; the sweep goes on.

Interruptions: the workers ignore Ctrl-C (the terminal sends it to every process
of the group; the parent decides). When the parent is interrupted (Ctrl-C,
SIGTERM, any exception), every worker is sent SIGTERM and, if it is still there
after :data:`GRACE` seconds or at a second interruption, SIGKILL; the exception
then goes on. A worker killed from outside by SIGINT, SIGTERM or SIGHUP (a
``kill`` of the whole process group) stops the sweep as an interruption of the
parent would (:class:`WorkerStopped`). On Linux a worker is also sent SIGTERM
when its parent ends, however it ends. A worker ends on SIGTERM through Python, so
the planner's engine processes it started are killed on the way out. No worker,
and so no resource tracker, is left behind.
"""

from __future__ import annotations

import multiprocessing
import signal
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any, TypeVar

from executor.errors import EXIT_INTERRUPTED, EXIT_TERMINATED, Interrupted

Item = TypeVar("Item")

#: Seconds a worker has to end after SIGTERM before it is killed.
GRACE = 1.0

#: Signals by which a worker stopped from outside ends the whole sweep, and the
#: sweep's exit code then (a hang-up ends it as SIGTERM does).
STOPPING: dict[int, int] = {
    signal.SIGINT: EXIT_INTERRUPTED,
    signal.SIGTERM: EXIT_TERMINATED,
    signal.SIGHUP: EXIT_TERMINATED,
}


class WorkerStopped(Interrupted):
    """A worker was stopped by a signal from outside: the sweep is interrupted.

    Attributes:
        signum: The signal that stopped it.
        exit_code: The exit code for that signal (130 or 143).
    """

    def __init__(self, signum: int) -> None:
        name = signal.Signals(signum).name
        super().__init__(
            f"interrupted: a worker was stopped by {name}", STOPPING[signum]
        )
        self.signum = signum


@dataclass(slots=True)
class _Worker:
    """One worker process, the parent's end of its pipe, and the item it has."""

    process: Any
    connection: Connection
    index: int | None = None


def run_pool(
    function: Callable[[Item], Any],
    items: Sequence[Item],
    workers: int,
    *,
    died: Callable[[Item, str], Any],
    done: Callable[[], None] | None = None,
) -> list[Any]:
    """Return ``function(item)`` for every item, computed in worker processes.

    Args:
        function: A module-level function (pickled by name for ``spawn``).
        items: Picklable arguments, one call each.
        workers: Processes (>= 1; no more than there are items are started).
        died: ``(item, why) -> result`` for an item whose worker died.
        done: Called once per finished item (a progress bar).

    Returns:
        The results, in item order.

    Raises:
        ValueError: If ``workers`` < 1.
        WorkerStopped: If a worker was stopped by SIGINT, SIGTERM or SIGHUP.
    """
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    results: list[Any] = [None] * len(items)
    context = multiprocessing.get_context("spawn")
    pending = list(range(len(items)))[::-1]  # popped from the end: item order
    pool: list[_Worker] = []
    try:
        pool += [_start(context, function) for _ in range(min(workers, len(items)))]
        while True:
            for worker in pool:
                if worker.index is None and pending:
                    worker.index = pending.pop()
                    worker.connection.send((worker.index, items[worker.index]))
            running = [w for w in pool if w.index is not None]
            if not running:
                break
            ready = wait(
                [w.connection for w in running] + [w.process.sentinel for w in running]
            )
            for worker in running:
                if (
                    worker.connection not in ready
                    and worker.process.sentinel not in ready
                ):
                    continue
                index = worker.index
                assert index is not None
                if worker.connection in ready and _receive(worker.connection, results):
                    worker.index = None
                else:
                    results[index] = died(items[index], _death(_ended(worker)))
                    pool[pool.index(worker)] = _start(context, function)
                if done is not None:
                    done()
        for worker in pool:
            worker.connection.send(None)  # the end: each worker returns
        for worker in pool:
            worker.process.join(GRACE)
    finally:
        _stop([w.process for w in pool])
    return results


def _start(context: Any, function: Callable[[Any], Any]) -> _Worker:
    """Start one worker process."""
    parent, child = context.Pipe()
    # Not a daemon: a run starts processes of its own (planner calls).
    process = context.Process(target=_serve, args=(child, function))
    process.start()
    child.close()
    return _Worker(process, parent)


def _receive(connection: Connection, results: list[Any]) -> bool:
    """Store a result that arrived; return False if the pipe closed instead."""
    try:
        index, result = connection.recv()
    except (EOFError, OSError):
        return False
    results[index] = result
    return True


def _ended(worker: _Worker) -> int:
    """Return the exit code of a worker whose pipe closed (killing it if need be).

    Raises:
        WorkerStopped: If it was stopped by SIGINT, SIGTERM or SIGHUP.
    """
    worker.connection.close()
    worker.process.join(GRACE)
    if worker.process.is_alive():
        worker.process.kill()
        worker.process.join()
    code = int(worker.process.exitcode or 0)
    for signum, exit_code in STOPPING.items():
        if code in (-signum, exit_code):  # killed by it, or exited on its handler
            raise WorkerStopped(signum)
    return code


def _death(code: int) -> str:
    """Return why a worker with exit code ``code`` died, in words.

    >>> _death(-11), _death(1)
    ('its worker died (SIGSEGV)', 'its worker died (exit 1)')
    """
    if code < 0:
        return f"its worker died ({signal.Signals(-code).name})"
    return f"its worker died (exit {code})"


def _stop(processes: Sequence[Any]) -> None:
    """End every worker still running: SIGTERM, then SIGKILL after the grace."""
    alive = [p for p in processes if p is not None and p.is_alive()]
    try:
        for process in alive:
            process.terminate()
        deadline = time.monotonic() + GRACE
        for process in alive:
            process.join(max(0.0, deadline - time.monotonic()))
    finally:  # also at a second Ctrl-C during the grace
        for process in alive:
            if process.is_alive():
                process.kill()
        for process in alive:
            process.join()


def _serve(connection: Connection, function: Callable[[Any], Any]) -> None:
    """A worker: call ``function`` on each item received until told to end.

    Ctrl-C is the parent's to handle. SIGTERM ends the worker through Python
    (``SystemExit``), so what the run holds is let go on the way out: the
    planner kills the engine processes it started (they run in sessions of
    their own, which no signal to this process reaches).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit_terminated)
    _die_with_parent()
    while True:
        try:
            message = connection.recv()
        except (EOFError, OSError):
            return  # the parent is gone
        if message is None:
            return
        index, item = message
        connection.send((index, function(item)))


def _exit_terminated(signum: int, frame: object) -> None:
    raise SystemExit(STOPPING[signal.SIGTERM])


def _die_with_parent() -> None:
    """Ask Linux to send SIGTERM to this process when its parent ends."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
