"""The library's rows of books seen by a hand camera with a limited view.

A scripted hand camera shows the books whose top faces lie within ``VIEW`` of
the point it looks down on (as a real one cuts the row at its border, or a
segmenter misses a book), so the skills' handling of what is not seen is tested
without a world.
"""

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

from executor.resolution.absence import GONE_LOOKS
from executor.scenarios.library.shelves import CartLayout, fit_row, stands_at
from executor.scenarios.library.skills import LibrarySkills
from executor.skills import SkillResult
from executor.trace import Trace

#: Half the width (m) of the scripted hand camera's view along the row.
VIEW = 0.3
#: The first shelf's level and the books' spacing (m).
TOP, SPACING = 1.0, 0.037
#: The overviews along the second shelf's length after a row search that came short.
ALONG_SHELF = len(LibrarySkills()._along_shelf())


@dataclass(frozen=True)
class Face:
    """A top face's percept as the fine approach reads it."""

    position_cov: tuple = ((1e-6, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, 0.0, 1e-6))


class ScriptedCamera(LibrarySkills):
    """The library skills over a hand camera that sees ``books`` within ``VIEW``."""

    def __init__(
        self, books: list[np.ndarray], hidden: tuple[int, ...] = (), view: float = VIEW
    ) -> None:
        super().__init__()
        self.books = books
        self.hidden = hidden
        self.view = view
        self.looks: list[np.ndarray] = []

    def _faces(self, ctx, point):
        self.looks.append(np.asarray(point[:2], dtype=float))
        return [
            (b.copy(), Face())
            for i, b in enumerate(self.books)
            if abs(b[0] - point[0]) < self.view and i not in self.hidden
        ]


def row(n: int, centre: float = 0.0) -> list[np.ndarray]:
    """Return ``n`` book top faces along x, ``SPACING`` apart, centred on ``centre``."""
    return [
        np.array([centre + (i - 0.5 * (n - 1)) * SPACING, 0.0, TOP]) for i in range(n)
    ]


def test_a_full_row_wider_than_one_overview_is_fitted_with_its_end_books() -> None:
    books = row(20)  # 0.70 m long, one overview sees 0.6 m of it
    skills = ScriptedCamera(books)
    first = [b for b in books if abs(b[0]) < VIEW]
    assert len(first) < 20
    layout = skills._fit_layout(None, first, np.array([0.0, 0.0, 0.8]), 0.0)  # type: ignore[arg-type]
    assert layout.books == 20
    assert abs(layout.spacing - SPACING) < 1e-9
    assert np.allclose(layout.offset, 0.0, atol=1e-9)


def test_the_spot_beside_the_row_is_past_an_end_book_the_overview_missed() -> None:
    books = row(3, centre=SPACING)  # at 0, s, 2s
    skills = ScriptedCamera(books)
    layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP)
    # The overview missed the book at 2s: the one at s was taken for the end.
    spot = skills._row_end(None, books[1], TOP, SPACING, layout)  # type: ignore[arg-type]
    assert isinstance(spot, np.ndarray)
    assert np.allclose(spot, [3 * SPACING, 0.0])


def test_the_spot_beside_a_row_end_seen_is_the_next_slot() -> None:
    books = row(3, centre=SPACING)
    skills = ScriptedCamera(books)
    layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP)
    spot = skills._row_end(None, books[2], TOP, SPACING, layout)  # type: ignore[arg-type]
    assert isinstance(spot, np.ndarray)
    assert np.allclose(spot, [3 * SPACING, 0.0])


def test_a_book_missed_inside_the_row_neither_shortens_it_nor_moves_its_centre() -> (
    None
):
    books = row(20)
    seen = [b for i, b in enumerate(books) if i not in (3, 4, 12)]
    layout = fit_row(seen, np.array([0.0, 0.0, 0.8]), 0.05, 0.0)
    assert layout.books == 20
    assert abs(layout.spacing - SPACING) < 1e-9
    assert np.allclose(layout.offset, 0.0, atol=1e-9)


def _context() -> SimpleNamespace:
    return SimpleNamespace(trace=Trace(), world=SimpleNamespace(time=0.0))


def test_a_cart_anchor_off_is_corrected_from_the_first_shelf_s_far_end_book() -> None:
    # Five books taken from the row's +x end: the far end book stays at -9.5 s.
    books = row(20)[:15]
    skills = ScriptedCamera(books)
    skills.state.far, skills.state.taken = -1, 5
    layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP)
    off = np.array([0.08, -0.03, 0.8])  # the cart anchor, 8 cm and 3 cm off
    ctx = _context()
    cart = skills._cart_from_row(ctx, off, layout)  # type: ignore[arg-type]
    assert np.allclose(cart, [0.0, 0.0, 0.8], atol=1e-9)
    assert len(skills.looks) == 1  # one overview, above where the far end should be
    assert np.allclose(skills.looks[0], [0.08 - 9.5 * SPACING, -0.03])
    (record,) = ctx.trace.of_kind("anchoring")
    assert record["symbol"] == "cart" and record["operation"] == "hand"


def test_the_cart_anchor_stays_when_the_first_shelf_is_empty() -> None:
    skills = ScriptedCamera([])
    skills.state.far, skills.state.taken = -1, 20
    layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP)
    off = np.array([0.08, 0.0, 0.8])
    assert skills._cart_from_row(_context(), off, layout) is off  # type: ignore[arg-type]
    assert skills.looks == []


@pytest.mark.parametrize(("sd", "fine"), [(0.015, True), (0.03, False)])
def test_the_cart_is_fine_for_the_row_s_first_book_by_both_covariances(
    sd: float, fine: bool
) -> None:
    # Anchor and layout covariances add: two 1.5 cm detections leave 2.1 cm, which
    # the 5 cm margin of the row's first book takes at 0.95; two 3 cm do not.
    skills = LibrarySkills()
    skills.state.layout_cov = np.diag([sd**2, sd**2])
    cov = np.diag([sd**2, sd**2, sd**2])
    anchor = SimpleNamespace(state=SimpleNamespace(position_cov=cov))
    call = SimpleNamespace(args=("book1", "load1"), anchors={"cart": anchor})
    assert skills._cart_fine(call) is fine  # type: ignore[arg-type]


def _split(books: list[np.ndarray]) -> list[np.ndarray]:
    """Return each book's top face as three regions across the shelf's depth."""
    return [
        b + np.array([dx, dy, 0.0])
        for b in books
        for dx, dy in ((0.0, -0.06), (0.003, 0.0), (-0.002, 0.07))
    ]


@pytest.mark.parametrize(
    ("standing", "done", "looks"),
    [(20, True, 2), (19, False, GONE_LOOKS + ALONG_SHELF)],
)
def test_the_row_s_last_look_counts_books_not_their_split_faces(
    standing: int, done: bool, looks: int
) -> None:
    # Each overview sees the whole row; one short, two more overviews above
    # the ends of the row seen count it again, then more along the row until
    # the search's budget is spent, then along the shelf's length (the split
    # faces of the row's books are no books moved off it).
    books = row(20)[:standing]  # the row's last book fell off its end, or not
    skills = ScriptedCamera(_split(books), view=0.8)
    skills.state.on_second_shelf = 20
    layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP)
    result = SkillResult(True)
    normal = np.array([0.0, 1.0])
    out = skills._row_done(None, np.zeros(2), normal, layout, TOP, result)  # type: ignore[arg-type]
    assert out.success is done
    assert len(skills.looks) == looks


def test_a_book_let_go_that_the_check_looks_missed_is_said_lost_at_every_attempt() -> (
    None
):
    # The book was let go on the second shelf and not seen standing there: a
    # later attempt to put it says why it is not in the hand, without a look.
    skills = ScriptedCamera(row(3))
    skills.state.lost["book9"] = "book9 was let go on the second shelf, and ..."
    call = SimpleNamespace(args=("book9", "load1"), anchors={})
    ctx = SimpleNamespace(held={}, trace=Trace(), world=SimpleNamespace(time=0.0))
    result = skills.put_on_cart(ctx, call)  # type: ignore[arg-type]
    assert not result.success
    assert result.message == skills.state.lost["book9"]
    assert skills.looks == []


def test_overviews_that_show_no_book_are_taken_until_they_are_evidence_of_absence() -> (
    None
):
    # Every book missed: the centre and the row's ends, then more overviews
    # spread along the row, GONE_LOOKS in all, before the books are said gone.
    skills = ScriptedCamera(row(20), hidden=tuple(range(20)))
    skills.state.layout = CartLayout(
        np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP
    )
    skills.state.taken = 19
    found, looks, near, refit = skills._first_row(None, np.zeros(2), TOP)  # type: ignore[arg-type]
    assert (found, looks, near, refit) == ([], GONE_LOOKS, False, False)
    along = sorted(float(p[0]) for p in skills.looks[3:])
    assert np.isclose(along[0], -9.5 * SPACING) and np.isclose(along[-1], 9.5 * SPACING)


def test_an_overview_that_shows_the_row_ends_the_search() -> None:
    books = row(20)
    skills = ScriptedCamera(books, hidden=tuple(range(1, 20)), view=0.05)
    skills.state.layout = CartLayout(
        np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP
    )
    skills.state.taken = 19  # book 0 is left, at the row's -x end
    found, looks, near, _ = skills._first_row(None, np.zeros(2), TOP)  # type: ignore[arg-type]
    assert len(found) == 1 and np.allclose(found[0], books[0])
    assert looks == 3 and near


def test_a_row_seen_above_the_first_look_s_level_is_the_first_shelf_s() -> None:
    # The first look measured a face 0.2 m below the row (no book of it): the
    # row seen above that level, before any book is taken, is fitted again.
    skills = ScriptedCamera(row(20), view=0.8)
    skills.state.layout = CartLayout(
        np.zeros(2), np.array([1.0, 0.0]), SPACING, 1, TOP - 0.2
    )
    found, looks, near, refit = skills._first_row(None, np.zeros(2), TOP - 0.2)  # type: ignore[arg-type]
    assert len(found) == 20 and looks == 1 and near and refit


def test_faces_above_the_level_once_books_are_taken_are_no_evidence_of_absence() -> (
    None
):
    skills = ScriptedCamera(row(20), view=0.8)
    skills.state.layout = CartLayout(
        np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP - 0.2
    )
    skills.state.taken = 3
    found, looks, near, refit = skills._first_row(None, np.zeros(2), TOP - 0.2)  # type: ignore[arg-type]
    assert (found, looks, near, refit) == ([], GONE_LOOKS, True, False)


def _row_end_search(
    books: list[np.ndarray], view: float, done: int, hidden: tuple[int, ...] = ()
) -> tuple[list[np.ndarray], int, bool]:
    """Return the second shelf's row-end search around 0 with ``done`` books put."""
    skills = ScriptedCamera(books, hidden=hidden, view=view)
    skills.state.layout = CartLayout(
        np.zeros(2), np.array([1.0, 0.0]), SPACING, 20, TOP
    )
    normal = np.array([0.0, 1.0])
    return skills._row_seen(None, np.zeros(2), np.zeros(2), normal, TOP, done)  # type: ignore[arg-type]


def test_the_second_shelf_s_row_end_is_not_found_only_after_the_shelf_s_length() -> (
    None
):
    # GONE_LOOKS overviews around where the row's end book should stand, then
    # overviews along the shelf's whole length.
    found, looks, near = _row_end_search(row(3), VIEW, 3, hidden=(0, 1, 2))
    assert (found, looks, near) == ([], GONE_LOOKS + ALONG_SHELF, False)


def test_the_row_s_end_book_moved_along_the_shelf_is_found_there() -> None:
    # A person moved the only book of the row 0.3 m along the shelf, beyond
    # the views of the overviews around its place; two overviews along the
    # shelf show it, and it is the row's end now.
    found, looks, near = _row_end_search([np.array([0.3, 0.0, TOP])], 0.15, 1)
    assert looks == GONE_LOOKS + ALONG_SHELF and near
    assert found and all(np.allclose(f, [0.3, 0.0, TOP]) for f in found)


def test_an_overview_beside_the_row_end_that_shows_a_book_ends_the_search() -> None:
    # The book stands 9 cm from where the first overview looks, beyond its view.
    found, looks, near = _row_end_search([np.array([0.09, 0.0, TOP])], 0.02, 1)
    assert len(found) == 1 and 1 < looks <= GONE_LOOKS and near


def _row_done(
    books: list[np.ndarray], put: int, view: float
) -> tuple[SkillResult, int]:
    """Return the second shelf row's last look's result and how many overviews."""
    skills = ScriptedCamera(books, view=view)
    skills.state.on_second_shelf = put
    skills.state.put = [f"book{i + 1}" for i in range(put)]
    layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), SPACING, put, TOP)
    normal = np.array([0.0, 1.0])
    out = skills._row_done(None, np.zeros(2), normal, layout, TOP, SkillResult(True))  # type: ignore[arg-type]
    return out, len(skills.looks)


def _last_look(books: list[np.ndarray], put: int, view: float) -> tuple[str, int]:
    """Return the message of a failing last look at the row, and how many overviews."""
    out, looks = _row_done(books, put, view)
    assert not out.success
    return out.message, looks


def test_the_row_s_last_look_says_books_not_detected_only_after_the_shelf_s_length() -> (
    None
):
    # No book of three in any overview: the two first, then more along the
    # row, GONE_LOOKS in all, as the first shelf's and the row end's searches,
    # then overviews along the shelf's whole length.
    message, looks = _last_look([], 3, VIEW)
    assert ALONG_SHELF == 4 and looks == GONE_LOOKS + ALONG_SHELF
    assert (
        "in 16 hand-camera overviews of the row and along the shelf's length, "
        "3 of book1, book2, book3 not detected (gone, moved out of view, or "
        "missed by the detector)"
    ) in message


def test_a_book_moved_along_the_shelf_beyond_the_row_s_looks_is_found_there() -> None:
    # A person moved the row's end book 0.3 m along the shelf: the row's
    # search, within a few centimetres of the row, does not see it; two of the
    # overviews along the shelf's length do, and the row is complete.
    books = [*row(2, centre=-0.5 * SPACING), np.array([0.36, 0.0, TOP])]
    out, looks = _row_done(books, 3, VIEW)
    assert out.success, out.message
    assert looks == GONE_LOOKS + ALONG_SHELF


def test_a_face_off_the_row_in_one_overview_only_is_no_book() -> None:
    # A face far along the shelf that a single overview shows (a spurious
    # detection is not seen again) does not complete the row.
    books = [*row(2, centre=-0.5 * SPACING), np.array([0.55, 0.0, TOP])]
    message, looks = _last_look(books, 3, 0.2)
    assert "show 2 of the 3 books" in message and "not detected" in message
    assert looks == GONE_LOOKS + ALONG_SHELF


@pytest.mark.parametrize("merged", [False, True])
def test_a_book_unseen_between_books_seen_is_not_said_gone(merged: bool) -> None:
    # The middle book of five is missed in every overview, or its top face is
    # merged with a neighbour's (one face between their places): the gap
    # between the books seen may hold it. One close look above the gap does
    # not show it either (the scripted camera shows the same faces).
    books = row(5)
    middle = [0.5 * (books[1] + books[2])] if merged else [books[1]]
    message, looks = _last_look([books[0], *middle, books[3], books[4]], 5, VIEW)
    assert looks == GONE_LOOKS + 1 + ALONG_SHELF
    assert "a gap between books of the row" in message and "gone" not in message
    assert "the close looks there do not show it" in message


@pytest.mark.parametrize(
    ("face", "hidden", "stands"),
    [
        ((0.0, 0.02), False, True),  # within a thickness of the spot
        ((-0.06, 0.005), True, True),  # far part hidden: in front of the spot
        ((-0.06, 0.005), False, False),  # nothing hides it: another place
        ((-0.06, 0.033), True, False),  # a neighbour's place along the row
        ((-0.1, 0.0), True, False),  # more than half a book in front
        ((0.05, 0.0), True, False),  # behind the spot: not what hiding shifts
    ],
)
def test_a_face_hidden_under_the_first_shelf_is_the_book_let_go_in_front_only(
    face, hidden, stands
) -> None:
    axis, inward = np.array([0.0, 1.0]), np.array([1.0, 0.0])
    assert (
        stands_at(np.array(face), hidden, np.zeros(2), axis, inward, 0.032, 0.18)
        is stands
    )
