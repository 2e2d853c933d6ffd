"""Retrospective book cataloguing (seed 000, Sec. III, Table I): machine-vision operations per mode.

The library scenario runs Tasks 1-5 for every book of a cart in the three modes; the
head-camera acquisitions that actually happen are counted (``mv_operations``), the hand
camera's apart. Every book's end state is checked on the world's ground truth. The
relative mode also shows the book holder's variance through the relation falling as the
hand camera refines it (the seed's Figs. 6-7 on the real run). The ``accuracy`` mode
(ours: it acquires only what a skill's tolerance needs) runs beside them, and with
``relative`` on further seeds, its head-camera operations counted per book.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import ClassVar

from executor.experiments.runs import Settings, table, tick
from executor.runner import PlanCache, run_in_world, world_params
from executor.scenarios.library import SCENARIO
from executor.trace import Trace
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

#: Seeds (the report's first ones) on which ``relative`` and ``accuracy`` are compared.
COMPARED_SEEDS = 10


def accuracy_target(books: int) -> int:
    """Return the most head-camera operations ``accuracy`` mode claims: 1.5 a book.

    >>> accuracy_target(20)
    30
    """
    return (3 * books) // 2


def per_book(records: Sequence[Mapping[str, object]]) -> tuple[int, ...]:
    """Return the head-camera acquisitions spent on each book, from a run's trace.

    An acquisition counts for the book of the step it was made for (the next
    step naming a book), or, after a recovery, for the step being recovered.

    >>> per_book([{"kind": "acquisition", "sensor": "camera"},
    ...           {"kind": "step", "action": "(take-from-cart book1 cart1)"},
    ...           {"kind": "step", "action": "(take-from-cart book2 cart1)"}])
    (1, 0)
    """
    counts: dict[str, int] = {}
    pending, last, recovering = 0, None, False
    for record in records:
        kind = record["kind"]
        if kind == "acquisition" and record.get("sensor") == "camera":
            if recovering and last is not None:
                counts[last] += 1
            else:
                pending += 1
        elif kind == "recovery":
            recovering = True
        elif kind == "skill":
            recovering = False
        elif kind == "step":
            books = [
                a
                for a in str(record["action"]).strip("()").split()
                if a.startswith("book")
            ]
            if books:
                last = books[0]
                counts[last] = counts.get(last, 0) + pending
                pending = 0
    if last is not None:
        counts[last] += pending
    ordered = sorted(counts, key=lambda b: int(b[4:]) if b[4:].isdigit() else 0)
    return tuple(counts[b] for b in ordered)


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
        failed_skills: Skill runs that failed (grasps, places, looks).
        recoveries: ``accuracy``: skipped acquisitions that proved needed.
        per_book: Head-camera acquisitions per book (:func:`per_book`).
        seed: The world seed.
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
    failed_skills: int = 0
    recoveries: int = 0
    per_book: tuple[int, ...] = ()
    seed: int = 0

    @property
    def expected(self) -> int:
        """Return the seed's count for this mode and number of books (our target)."""
        if self.mode == "accuracy":
            return accuracy_target(self.books)
        return table_one(self.mode, self.books)

    @property
    def counted(self) -> bool:
        """Return whether the count is the seed's (``accuracy``: within the target)."""
        if self.mode == "accuracy":
            return self.mv_operations <= self.expected
        return self.mv_operations == self.expected


@dataclass(frozen=True, slots=True)
class LibraryResult:
    """The runs per mode, for one world seed.

    Attributes:
        runs: Mode -> its run (read-only).
        seed: The world seed.
    """

    runs: Mapping[str, LibraryRun]
    seed: int
    compared: tuple[Mapping[str, LibraryRun], ...] = ()

    title: ClassVar[str] = "Library cataloguing, Table I (seed 000, Sec. III)"
    claim: ClassVar[str] = (
        "8 / 6+4(n-1) / 4+2(n-1) machine-vision operations (none / absolute / relative), "
        "every book catalogued and returned; ours: accuracy at most 1.5 n, no more "
        "failed skills than relative"
    )

    def __post_init__(self) -> None:
        if not self.runs:
            raise ValueError("the library experiment ran no mode")
        object.__setattr__(self, "runs", MappingProxyType(dict(self.runs)))
        object.__setattr__(
            self, "compared", tuple(MappingProxyType(dict(c)) for c in self.compared)
        )

    @property
    def met(self) -> bool:
        """Return whether every mode counted its figure and finished every book.

        ``accuracy`` also fails no more skills than ``relative`` on the seed.
        """
        groups = [self.runs, *self.compared]
        return all(
            r.counted and r.done == r.books and r.success
            for runs in groups
            for r in runs.values()
        ) and all(
            runs["accuracy"].failed_skills <= runs["relative"].failed_skills
            for runs in groups
            if "accuracy" in runs and "relative" in runs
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
                f"≤ {r.expected} (ours)" if r.mode == "accuracy" else r.expected,
                tick(r.counted),
                PRINTED_TOTALS.get(r.mode, "—") if r.books == BOOKS else "—",
                r.hand_camera,
                f"{r.done}/{r.books}",
                r.replans,
                r.failed_skills,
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
                    "failed skills",
                ],
                rows,
            ),
        ]
        lines += self._accuracy_lines()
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

    def _accuracy_lines(self) -> list[str]:
        """Return the per-seed comparison and the per-book operations of ``accuracy``."""
        rows = []
        for runs in (self.runs, *self.compared):
            acc, rel = runs.get("accuracy"), runs.get("relative")
            if acc is None or rel is None:
                continue
            rows.append(
                [
                    acc.seed,
                    rel.mv_operations,
                    acc.mv_operations,
                    f"{acc.done}/{acc.books}",
                    f"{rel.failed_skills} / {acc.failed_skills}",
                    acc.recoveries,
                    _spread(rel.per_book),
                    _spread(acc.per_book),
                ]
            )
        if not rows:
            return []
        return [
            "",
            "`accuracy` (ours): before each skill the Eq. 1 accuracy of every "
            "anchor it needs is predicted (the relation net, the parkings since the "
            "anchor's epoch, the hand camera's holder measurements of Tasks 2 and 4, "
            "combined) against the tolerance the skill states in its present state "
            "(Task 5 needs the cart's accuracy for the first book of the second "
            "shelf's row, and for the next by the end book's margin to the shelf's "
            "end), and the head camera acquires only what falls short, choosing which "
            "object to detect (Sec. II-C). Per seed, beside `relative`; the last two "
            "columns are the per-book distributions of head-camera operations (count "
            "× operations a book):",
            "",
            table(
                [
                    "seed",
                    "relative MV",
                    "accuracy MV",
                    "accuracy books done",
                    "failed skills (relative / accuracy)",
                    "recoveries",
                    "relative per book",
                    "accuracy per book",
                ],
                rows,
            ),
        ]


def _spread(per_book: Sequence[int]) -> str:
    """Return a per-book distribution as ``count×operations``, fewest first.

    >>> _spread((4, 2, 2))
    '2×2, 1×4'
    """
    counts = Counter(per_book)
    return ", ".join(f"{n}×{k}" for k, n in sorted(counts.items()))


def run_library(
    mode: str,
    seed: int,
    books: int,
    plans: PlanCache,
    detector: str | None = None,
) -> LibraryRun:
    """Run one cart of ``books`` books in ``mode`` and score it on the world's truth.

    ``detector``: the camera detector (None: the world's default).
    """
    params = world_params(SCENARIO, {"books": books, "detector": detector})
    trace = Trace()
    with SCENARIO.make_world(seed=seed, **params) as world:
        assert isinstance(world, LibraryWorld)
        report = run_in_world(SCENARIO, world, seed, mode, trace=trace, plans=plans)
        states = world.book_states()
    extra = report.extra
    failed = sum(not r["success"] for r in trace.of_kind("skill"))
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
        failed_skills=failed,
        recoveries=len(trace.of_kind("recovery")),
        per_book=per_book(trace.records),
        seed=seed,
    )


def run(settings: Settings, plans: PlanCache) -> LibraryResult:
    """Run the library for the first seed in every mode of ``settings`` and ``accuracy``.

    ``relative`` and ``accuracy`` are also run on the next seeds (up to
    :data:`COMPARED_SEEDS` in all).
    """
    seed = settings.seeds[0]
    modes = tuple(dict.fromkeys((*settings.modes, "accuracy")))
    compared = tuple(
        {
            mode: run_library(mode, other, BOOKS, plans, settings.detector)
            for mode in ("relative", "accuracy")
        }
        for other in settings.seeds[1:COMPARED_SEEDS]
    )
    return LibraryResult(
        {
            mode: run_library(mode, seed, BOOKS, plans, settings.detector)
            for mode in modes
        },
        seed,
        compared,
    )
