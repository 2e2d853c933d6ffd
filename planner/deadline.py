"""A wall-clock limit that also interrupts work with no checks of its own.

The search checks its deadline between steps, but reading a large PDDL file, grounding it and
unified-planning's compilations run for seconds to minutes without a check. :func:`time_limit`
arms a real-time alarm (``SIGALRM``) that raises :class:`DeadlineReached` wherever the main
thread is at the deadline; supervised children are killed on the way out
(:mod:`planner.classical.process`). Forked children do not inherit the alarm.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

#: The longest time limit (s), about 11.6 days: a longer one overflows the alarm's
#: timer on some platforms (``time_t``), and no job here is meant to run that long.
MAX_TIMEOUT = 1_000_000.0


class DeadlineReached(BaseException):
    """The time limit passed (a ``BaseException``, so no ``except Exception`` swallows it)."""


def check_timeout(timeout: float) -> float:
    """Return ``timeout`` if it is a positive number of seconds, at most :data:`MAX_TIMEOUT`.

    >>> check_timeout(2.5)
    2.5

    Raises:
        ValueError: for zero, negative, NaN, infinite or too large values.
    """
    if not isinstance(timeout, (int, float)) or not math.isfinite(timeout):
        raise ValueError(f"timeout must be a finite number of seconds, got {timeout!r}")
    if timeout <= 0:
        raise ValueError(f"timeout must be positive, got {timeout!r}")
    if timeout > MAX_TIMEOUT:
        raise ValueError(
            f"timeout must be at most {MAX_TIMEOUT:.0f} s, got {timeout!r}"
        )
    return float(timeout)


def _raise(signum, frame):  # type: ignore[no-untyped-def]
    raise DeadlineReached("time limit reached")


@contextmanager
def time_limit(deadline: float) -> Iterator[None]:
    """Raise :class:`DeadlineReached` in the block once ``time.monotonic()`` passes ``deadline``.

    Outside the main thread (signals reach only it) the block runs unguarded and relies on
    its own checks. An alarm already armed that rings first is left alone; one that rings
    later is restored, with its remaining time, when the block ends.

    Args:
        deadline: the end, on the ``time.monotonic()`` clock.

    Raises:
        DeadlineReached: at the deadline, from wherever the block is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    now = time.monotonic()
    outer_left, _ = signal.getitimer(signal.ITIMER_REAL)
    if outer_left and now + outer_left <= deadline:
        yield  # the outer alarm rings first
        return
    if now >= deadline:
        raise DeadlineReached("time limit reached")
    outer_handler = signal.signal(signal.SIGALRM, _raise)
    outer_hook = sys.unraisablehook

    def ring_again(unraisable: sys.UnraisableHookArgs) -> None:
        # The alarm rang inside a __del__ or a gc callback, where Python prints the
        # exception and drops it: ring again at once, in code that can raise.
        if isinstance(unraisable.exc_value, DeadlineReached):
            signal.setitimer(signal.ITIMER_REAL, 1e-3)
        else:
            outer_hook(unraisable)

    sys.unraisablehook = ring_again
    # No timer here counts further than MAX_TIMEOUT (longer ones overflow time_t).
    signal.setitimer(signal.ITIMER_REAL, min(max(deadline - now, 1e-4), MAX_TIMEOUT))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        sys.unraisablehook = outer_hook
        signal.signal(signal.SIGALRM, outer_handler)
        if outer_left:
            left = now + outer_left - time.monotonic()
            signal.setitimer(signal.ITIMER_REAL, max(left, 1e-4))
