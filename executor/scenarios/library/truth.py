"""The library run's truth: every book catalogued and on the second shelf.

The task is the whole cart (every cart, with ``--carts``); ``world.book_states()``
is every book's true end state, the replaced carts' books included. What the
evaluator also keeps: the objects each hand-camera image showed
(``world.hand_views``), the books each image's percepts were
(``world.hand_detected``), the book each grasp took (``world.grasped``) and the
books a person took away (``world.removed``).

Claims scored:

* a failure stating that the robot does not hold a book: denied when the
  gripper truly holds it (``world.held_object()``);
* a failure saying the first shelf's books are gone, or out of sight, after
  the hand camera's last overviews (the cause says how many, ``in K
  hand-camera overviews``): denied unless at least as many of the books no
  grasp took as it says (``M of the N books ... should still stand``) were
  taken away, or are in none of those K images;
* a failure saying a book the first look did not show was not detected in
  the hand camera's last K overviews of the first shelf, once the ones it
  showed were taken (``and the 2 books the first look showed are taken:
  book3 not detected``): denied unless one of the books no grasp took was
  taken away, or was none of the detector's percepts of those K images;
* a failure saying books put on the second shelf were not detected in the
  hand camera's last K overviews (``where book1 was put: book1 not detected``;
  ``M of book1, book2, book3 not detected``, after overviews along the
  shelf's whole length), whether gone, moved out of view or missed by the
  detector: denied unless at least as many of them as it says were taken
  away, or were none of the detector's percepts of those K images
  (``world.hand_detected``). A book the detector gave and the robot set
  aside was detected. Each name is the book the grasps of that name took
  (the trace's successful ``take-from-cart`` and ``take-from-holder`` steps,
  in order, against ``world.grasped``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Any

from executor.experiments.robustness.truth import Verdict

#: A failure stating what the gripper does not hold.
_NOT_HOLDING = re.compile(r"the robot is not holding (\S+)")

#: The first shelf's books not taken yet, said gone after K overviews.
_FIRST = re.compile(
    r"in (\d+) hand-camera overviews?, where (\d+) of the \d+ books the first "
    r"look showed should still stand: .*\(gone, or out of sight\)"
)

#: Books put on the second shelf that K hand-camera images did not detect.
_UNDETECTED = r"not detected \(gone, moved out of view, or missed by the detector\)"
#: A book the first look did not show, after every one it showed was taken.
_UNSHOWN = re.compile(
    r"in (\d+) hand-camera overviews?, and the \d+ books? the first look showed "
    r"are taken: \S+ " + _UNDETECTED
)
_SECOND = re.compile(
    r"in (\d+) hand-camera overviews? above the row's end and along the shelf's "
    r"length, where (\S+) was put: \S+ " + _UNDETECTED
)
_ROW = re.compile(
    r"in (\d+) hand-camera overviews? of the row and along the shelf's length, "
    r"(\d+) of ((?:book\d+, )*book\d+) " + _UNDETECTED
)

#: The skills that grasp a book, one grasp each when they succeed.
_GRASPING = ("take-from-cart", "take-from-holder")


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether every book is truly catalogued and on the second shelf.

    Args:
        world: The open library world (its evaluator-only truth).
        trace: The run's trace (the grasping steps, for the books' names).
        report: The run's report (its failure cause).
    """
    states = world.book_states()
    done = sum(s.catalogued and s.on_second_shelf for s in states.values())
    denied = "" if report.success else _denied(world, trace, report.reason)
    return Verdict(
        bool(states) and done == len(states),
        f"{done}/{len(states)} books catalogued on the second shelf",
        denied=denied,
    )


def _denied(world: Any, trace: Any, reason: str) -> str:
    """Return what of the failure's cause the truth denies ("" for nothing)."""
    match = _NOT_HOLDING.search(reason)
    if match and world.held_object() == match.group(1):
        return f"the robot is not holding {match.group(1)}: the gripper holds it"
    first = _FIRST.search(reason)
    if first:
        untaken = [n for n in world.book_states() if n not in world.grasped]
        return _gone_denied(world, untaken, int(first.group(2)), int(first.group(1)))
    unshown = _UNSHOWN.search(reason)
    if unshown:
        untaken = [n for n in world.book_states() if n not in world.grasped]
        return _detected_denied(world, untaken, 1, int(unshown.group(1)))
    second = _SECOND.search(reason)
    if second:
        books = _books_of(world, trace, [second.group(2)])
        return _detected_denied(world, books, 1, int(second.group(1)))
    row = _ROW.search(reason)
    if row:
        books = _books_of(world, trace, row.group(3).split(", "))
        return _detected_denied(world, books, int(row.group(2)), int(row.group(1)))
    return ""


def _books_of(world: Any, trace: Any, symbols: Iterable[str]) -> list[str | None]:
    """Return the book each symbol's last grasp took (None: no grasp of it)."""
    steps = [
        r["action"].split()[1]
        for r in trace.of_kind("skill")
        if r.get("success") and r["action"].split()[0] in _GRASPING
    ]
    took = dict(zip(steps, world.grasped, strict=False))
    return [took.get(symbol) for symbol in symbols]


def _gone_denied(world: Any, books: list[str | None], gone: int, looks: int) -> str:
    """Return the denial of "``gone`` of ``books`` gone, or out of sight" ("" if it holds).

    A book counts as gone, or out of sight, when it was taken away or is in
    none of the last ``looks`` hand-camera images (``world.hand_views``); a
    book of unknown name (None) counts as there and in view.
    """
    return _absent_denied(
        world, world.hand_views, books, gone, looks, ("gone, or out of sight", "there")
    )


def _detected_denied(
    world: Any, books: list[str | None], missed: int, looks: int
) -> str:
    """Return the denial of "``missed`` of ``books`` not detected" ("" if it holds).

    A book counts as not detected when it was taken away or none of the
    detector's percepts of the last ``looks`` hand-camera images was it
    (``world.hand_detected``): a book the detector gave and the robot set
    aside was detected. A book of unknown name (None) counts as detected.
    """
    return _absent_denied(
        world, world.hand_detected, books, missed, looks, ("not detected", "detected")
    )


def _absent_denied(
    world: Any,
    images: list[frozenset[str]],
    books: list[str | None],
    count: int,
    looks: int,
    words: tuple[str, str],
) -> str:
    """Return the denial that ``count`` of ``books`` are absent from the last ``looks`` images.

    ``images`` holds each hand-camera image's books (in view, or detected);
    a book is absent when it was taken away or is in none of the last
    ``looks``. ``words`` name the claim and its contrary, for the denial.
    """
    recent = images[-looks:] if looks > 0 else []
    away = [
        b
        for b in books
        if b is not None and (b in world.removed or not any(b in i for i in recent))
    ]
    if len(away) >= count:
        return ""
    present = [b or "a book never grasped" for b in books if b not in away]
    claim, contrary = words
    return (
        f"{count} of {len(books)} books {claim}: {', '.join(present)} "
        f"{contrary}, in the last {looks} hand-camera image(s)"
    )
