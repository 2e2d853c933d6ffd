"""Supervised child processes: fork, own process group, address-space limit, kill tree.

Each job runs in a forked child that starts a new session (process group), works in a private
temporary directory (unified-planning's fast-downward writes ``output.sas`` into the working
directory, so calls sharing one corrupt each other) and runs under an address-space limit that
its own children (the fast-downward translator and search) inherit. When a job runs past its
time limit, the parent kills the whole process tree: no process outlives a job. Several jobs
run side by side, one child each.

Nothing here knows about planning: :class:`Supervisor` runs ``work(job)`` for each job and
reports how each child ended (:class:`ChildOutcome`).
"""

from __future__ import annotations

import os
import resource
import shutil
import signal
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from multiprocessing import get_context
from multiprocessing.connection import Connection, wait
from typing import Any, Generic, TypeVar

Job = TypeVar("Job")
#: Signals held while a child is forked and registered.
_HELD = {signal.SIGALRM, signal.SIGINT, signal.SIGTERM}


class Ended(Enum):
    """How a supervised child ended."""

    RETURNED = "returned"  # ``work`` returned a value
    RAISED = "raised"  # ``work`` raised; the message is the exception's last line
    MEMORY = "memory"  # ``work`` raised MemoryError (the address-space limit)
    TIMEOUT = "timeout"  # killed at its deadline
    DIED = "died"  # exited without reporting (killed by a signal, crashed)


@dataclass(frozen=True, slots=True)
class ChildOutcome:
    """The end of one child: how, its value (``RETURNED``) or message, its wall time."""

    ended: Ended
    value: Any = None
    message: str = ""
    seconds: float = 0.0


@dataclass(slots=True)
class _Running(Generic[Job]):
    job: Job
    process: Any
    deadline: float
    workdir: str
    started: float = field(default_factory=time.monotonic)


class Supervisor(Generic[Job]):
    """Run jobs in supervised children, at most ``parallel`` at once.

    Args:
        memory_limit: address-space limit of each child in bytes, its children included.
        parallel: children running at once (default: ``os.cpu_count()``).

    Attributes:
        started: children started so far.
        last_pids: pids of the children of the last :meth:`run`.
        last_workdirs: their work directories (all removed when :meth:`run` returns).
    """

    def __init__(self, memory_limit: int, parallel: int | None = None) -> None:
        if memory_limit <= 0:
            raise ValueError(f"memory limit must be positive, got {memory_limit}")
        self.memory_limit = memory_limit
        self.parallel = parallel or os.cpu_count() or 1
        self.started = 0
        self.last_pids: list[int] = []
        self.last_workdirs: list[str] = []

    def run(
        self,
        pending: list[Job],
        work: Callable[[Job], Any],
        timeout: float,
        on_end: Callable[[Job, ChildOutcome, list[Job]], None],
    ) -> None:
        """Run ``work(job)`` in a child for every job of ``pending`` (consumed in order).

        ``on_end(job, outcome, pending)`` is called in the parent as each child ends; it may
        rewrite the jobs not yet started in place. When this returns, or raises (Ctrl-C,
        SIGTERM, a deadline alarm), no child or descendant of one is left running.

        Args:
            pending: the jobs; the list is emptied.
            work: runs in the child; its value must pickle.
            timeout: wall-clock limit of each child, seconds.
            on_end: called once per job, in the order the children end.
        """
        ctx = get_context("fork")
        running: dict[Connection, _Running[Job]] = {}
        self.last_pids = []
        self.last_workdirs = []
        try:
            while pending or running:
                while pending and len(running) < self.parallel:
                    job = pending.pop(0)
                    parent, child = ctx.Pipe(duplex=False)
                    # The parent owns the work directory: a killed child cannot clean up.
                    workdir = tempfile.mkdtemp(prefix="anchorplan-")
                    proc = ctx.Process(
                        target=self._child,
                        args=(child, work, job, workdir),
                        daemon=False,
                    )
                    started = time.monotonic()
                    # An alarm or Ctrl-C between the fork and the bookkeeping would leave
                    # a child nobody kills: those signals wait until it is registered.
                    held = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
                    try:
                        proc.start()
                        running[parent] = _Running(
                            job, proc, started + timeout, workdir, started
                        )
                    finally:
                        signal.pthread_sigmask(signal.SIG_SETMASK, held)
                    self.started += 1
                    self.last_pids.append(proc.pid)  # type: ignore[arg-type]
                    self.last_workdirs.append(workdir)
                    child.close()
                now = time.monotonic()
                next_deadline = min(r.deadline for r in running.values())
                ready = wait(list(running), timeout=max(0.0, next_deadline - now))
                now = time.monotonic()
                for conn in list(running):
                    entry = running[conn]
                    if conn in ready:
                        try:
                            ended, value = conn.recv()
                        except EOFError:
                            ended, value = Ended.DIED, "process died"
                    elif now >= entry.deadline:
                        ended, value = Ended.TIMEOUT, "timed out"
                    else:
                        continue
                    kill_tree(entry.process.pid)
                    entry.process.join()
                    shutil.rmtree(entry.workdir, ignore_errors=True)
                    conn.close()
                    del running[conn]
                    seconds = now - entry.started
                    if ended is Ended.RETURNED:
                        outcome = ChildOutcome(ended, value, seconds=seconds)
                    else:
                        outcome = ChildOutcome(ended, message=value, seconds=seconds)
                    on_end(entry.job, outcome, pending)
        finally:  # interrupted: leave nothing running, no directory behind
            for entry in running.values():
                kill_tree(entry.process.pid)
                entry.process.join()
                shutil.rmtree(entry.workdir, ignore_errors=True)

    def _child(
        self, conn: Connection, work: Callable[[Job], Any], job: Job, workdir: str
    ) -> None:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)  # held by the parent at fork
        os.setsid()
        become_subreaper()  # orphaned engine processes stay below us, where we find them
        try:
            resource.setrlimit(
                resource.RLIMIT_AS, (self.memory_limit, self.memory_limit)
            )
            os.chdir(workdir)  # engines write their files here
            conn.send((Ended.RETURNED, work(job)))
        except MemoryError:
            conn.send((Ended.MEMORY, "memory limit reached"))
        except BaseException as error:  # report, never hang the parent
            last = traceback.format_exception_only(type(error), error)[-1].strip()
            conn.send((Ended.RAISED, last))
        finally:
            conn.close()
            os._exit(0)


def become_subreaper() -> None:
    """Make orphaned descendants re-parent to this process (Linux), not to init."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def _parents() -> dict[int, int]:
    """Return ``pid -> parent pid`` for every process, read from ``/proc``."""
    out: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            out[int(entry)] = int(fields[1])
    return out


def descendants(pid: int) -> list[int]:
    """Return the pids of every process below ``pid``."""
    children: dict[int, list[int]] = {}
    for child, parent in _parents().items():
        children.setdefault(parent, []).append(child)
    found: list[int] = []
    stack = [pid]
    while stack:
        for child in children.get(stack.pop(), ()):
            found.append(child)
            stack.append(child)
    return found


def kill_tree(pid: int) -> None:
    """Kill ``pid`` and everything below it, whatever session or group they moved to.

    unified-planning starts fast-downward with ``start_new_session=True``, so killing the
    call's process group alone misses the driver, translator and search. The tree is frozen
    first (SIGSTOP), so nothing forks while it is collected, then killed.
    """
    victims: set[int] = set()
    for _ in range(3):
        new = [p for p in [pid, *descendants(pid)] if p not in victims]
        if not new:
            break
        for p in new:
            _signal(p, signal.SIGSTOP)
        victims.update(new)
    for p in victims:
        _signal(p, signal.SIGKILL)
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _signal(pid: int, sig: int) -> None:
    try:
        os.kill(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass
