"""Retrospective book cataloguing (seed 000, Sec. III, Table I): machine-vision operations per mode.

The library scenario runs Tasks 1-5 for every book of a cart in the three modes; the
head-camera acquisitions that actually happen are counted (``mv_operations``), the hand
camera's apart. Every book's end state is checked on the world's ground truth. The
relative mode also shows the book holder's variance through the relation falling as the
hand camera refines it (the seed's Figs. 6-7 on the real run).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import ClassVar

import worlds
from executor.experiments.runs import Settings, table, tick
from executor.runner import PlanCache, run_in_world, scenario, world_params
from worlds.library import LibraryWorld

#: Books per cart in the seed's Table I.
BOOKS = 20


def table_one(mode: str, books: int) -> int:
    """Return the seed's Table I count for ``books`` books in ``mode``.

    >>> [table_one(m, 20) for m in ("none", "absolute", "relative")]
    [160, 82, 42]
    """
    first, further = {"none": (8, 8), "absolute": (6, 4), "relative": (4, 2)}[mode]
    return first + further * (books - 1)


#: The totals for 20 books as Table I of seed 000 prints them (its prose says 140
#: for ``none``). They are not what its own per-book counts give (160 / 82 / 42,
#: :func:`table_one`): 42 and 22 are the totals for 10 books.
PRINTED_TOTALS = {"none": 160, "absolute": 42, "relative": 22}


@dataclass(frozen=True, slots=True)
class LibraryRun:
    """One mode's run of the whole cart.

    Attributes:
        mode: Anchoring mode.
        mv_operations: Head-camera acquisitions counted.
        hand_camera: Hand-camera images (fine approaches, counted apart).
        done: Books catalogued and standing on the second shelf (ground truth).
        books: Books on the cart.
        replans: Replans of the run.
        success: What the executor reported.
        holder_variance: The holder's (σ²x, σ²y) per book, as used at the cart.
        holder_accuracy: Its Eq. 1 accuracy per book.
    """

    mode: str
    mv_operations: int
    hand_camera: int
    done: int
    books: int
    replans: int
    success: bool
    holder_variance: tuple[tuple[float, float], ...]
    holder_accuracy: tuple[float, ...]

    @property
    def expected(self) -> int:
        """Return the seed's count for this mode and number of books."""
        return table_one(self.mode, self.books)


@dataclass(frozen=True, slots=True)
class LibraryResult:
    """The runs per mode, for one world seed.

    Attributes:
        runs: Mode -> its run (read-only).
        seed: The world seed.
    """

    runs: Mapping[str, LibraryRun]
    seed: int

    title: ClassVar[str] = "Library cataloguing, Table I (seed 000, Sec. III)"
    claim: ClassVar[str] = (
        "8 / 6+4(n-1) / 4+2(n-1) machine-vision operations (none / absolute / relative), "
        "every book catalogued and returned"
    )

    def __post_init__(self) -> None:
        if not self.runs:
            raise ValueError("the library experiment ran no mode")
        object.__setattr__(self, "runs", MappingProxyType(dict(self.runs)))

    @property
    def met(self) -> bool:
        """Return whether every mode counted the seed's figure and finished every book."""
        return all(
            r.mv_operations == r.expected and r.done == r.books and r.success
            for r in self.runs.values()
        )

    def measured(self) -> str:
        """Return the counts per mode."""
        return (
            " / ".join(f"{r.mode} {r.mv_operations}" for r in self.runs.values())
            + f" for {next(iter(self.runs.values())).books} books"
        )

    def markdown(self) -> str:
        """Return the section: the counts per mode and the holder's variance."""
        rows = [
            [
                f"`{r.mode}`",
                r.mv_operations,
                r.expected,
                tick(r.mv_operations == r.expected),
                PRINTED_TOTALS[r.mode] if r.books == BOOKS else "—",
                r.hand_camera,
                f"{r.done}/{r.books}",
                r.replans,
            ]
            for r in self.runs.values()
        ]
        lines = [
            f"## {self.title}",
            "",
            f"One cart, world seed {self.seed}. `mv_operations` counts the stereo (head) "
            "camera acquisitions that happened, those of obstacles included; the hand "
            "camera of the fine approach is counted apart. Book end states are read from "
            "the world's ground truth. The expected count follows Table I's per-book "
            "columns (8 / 8, 6 / 4, 4 / 2 for the first / each further book); the "
            "totals for 20 books that Table I prints are 160 / 42 / 22 (and 140 in "
            "its prose), which its own per-book counts do not give: 42 and 22 are "
            "the totals for 10 books.",
            "",
            table(
                [
                    "mode",
                    "MV operations",
                    "from Table I's per-book counts",
                    "",
                    "Table I's printed total",
                    "hand camera",
                    "books done",
                    "replans",
                ],
                rows,
            ),
        ]
        relative = self.runs.get("relative")
        if relative is not None and relative.holder_variance:
            shown = sorted({0, 1, 2, 4, len(relative.holder_variance) - 1})
            lines += [
                "",
                "The book holder as the relative mode uses it at the cart (derived through "
                "the cart-holder relation, refined by the hand camera at every placing):",
                "",
                table(
                    ["book", "σ²x (m²)", "σ²y (m²)", "accuracy (ε = 1 cm)"],
                    [
                        [
                            k + 1,
                            f"{relative.holder_variance[k][0]:.2e}",
                            f"{relative.holder_variance[k][1]:.2e}",
                            f"{relative.holder_accuracy[k]:.3f}",
                        ]
                        for k in shown
                        if k < len(relative.holder_variance)
                    ],
                ),
            ]
        return "\n".join(lines)


def run_library(mode: str, seed: int, books: int, plans: PlanCache) -> LibraryRun:
    """Run one cart of ``books`` books in ``mode`` and score it on the world's truth."""
    spec = scenario("library")
    params = world_params(spec, {"books": books})
    with worlds.make_world(spec.world, seed=seed, **params) as world:
        assert isinstance(world, LibraryWorld)
        report = run_in_world("library", world, seed, mode, plans=plans)
        states = world.book_states()
    extra = report.extra
    return LibraryRun(
        mode=mode,
        mv_operations=report.mv_operations,
        hand_camera=report.hand_camera,
        done=sum(s.catalogued and s.on_second_shelf for s in states.values()),
        books=len(states),
        replans=report.replans,
        success=report.success,
        holder_variance=tuple(tuple(v) for v in extra.get("holder_variance", ())),
        holder_accuracy=tuple(extra.get("holder_accuracy", ())),
    )


def run(settings: Settings, plans: PlanCache) -> LibraryResult:
    """Run the library for the first seed in every mode of ``settings``."""
    seed = settings.seeds[0]
    return LibraryResult(
        {mode: run_library(mode, seed, BOOKS, plans) for mode in settings.modes}, seed
    )
