"""An object a person took away: the failure names it gone, and the truth checks it."""

from dataclasses import dataclass, field

import pytest

from executor.core.outcome import GONE
from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import Task, run_task, settings_of
from executor.scenarios import scenario
from executor.scenarios.library.second_shelf import NOT_DETECTED
from executor.scenarios.library.truth import truth as library_truth
from executor.trace import Trace
from worlds.library.scenario import BookState

REMOVE = Condition(disturb="remove", disturb_rate=1.0)


def _row(name: str, seed: int, condition: Condition = REMOVE) -> dict:
    spec = scenario(name)
    return run_task(Task(spec, seed, condition, settings_of(spec, {})))


def test_a_case_taken_away_is_said_gone_after_images_of_its_empty_place() -> None:
    """Seed 11201: c is taken away before the robot looks for it; every image
    toward its expected place shows nothing of the class near c's place."""
    row = _row("suitcase", 11201)
    assert row["disturbances"] == ["c taken away"]
    assert row["outcome"] == "honest_failure", row
    assert row["reason"].startswith("c: nothing in view matches")
    assert (
        f"images in a row showed c's expected place and nothing that may be c {GONE}"
        in row["reason"]
    )
    assert row["denied"] == ""


def test_a_case_whose_place_is_too_near_to_be_in_view_is_looked_at_from_farther() -> (
    None
):
    """Seed 16327: every case is taken away; before b, the robot stands 0.66 m
    from c's expected place, too near for an image to show it. Once a Find of
    c failed it backs off, facing the place, and its images then say c gone."""
    row = _row("suitcase", 16327)
    assert row["outcome"] == "honest_failure", row
    assert f"nothing that may be c {GONE}" in row["reason"], row
    assert row["denied"] == ""


def test_a_detector_that_never_fires_says_nothing_is_gone() -> None:
    """Every object missed in every image (miss 1): Find fails on b, but a
    detector that has shown nothing of the class says nothing of b's place, so
    b is not said gone while it stands in view."""
    row = _row("suitcase", 11201, Condition(miss=1.0))
    assert not row["success"] and row["reason"].startswith("b: nothing in view")
    assert GONE not in row["reason"]
    assert row["outcome"] == "honest_failure", row


def test_a_match_another_anchor_holds_at_the_place_is_no_absence() -> None:
    """Seed 9429, noise x4: b's anchor went onto c (a Track over the drive of
    observe b), read c's front as b's, and holds c's percept at c's expected
    place, 1.8 m from where b is expected. Find(c) does not call c gone: b is
    found anew, its label read again, and the run ends before b, the labelled
    case."""
    row = _row("suitcase", 9429, Condition(noise_scale=4.0))
    assert row["outcome"] == "true_success", row
    assert row["truth_detail"] == "label on b, robot before b", row


def test_a_conflict_names_the_anchor_that_holds_the_match() -> None:
    """The message of a Find that left out a match at its expected place names
    the anchor that holds it, and says nothing is gone (seed 9429, noise x4, the
    oracle detector's case)."""
    from executor.runner import run_in_world, world_params
    from executor.trace import Trace

    spec = scenario("suitcase")
    options = {**Condition(noise_scale=4.0).options(), "detector": "oracle"}
    trace = Trace()
    with spec.make_world(seed=9429, **world_params(spec, options)) as world:
        run_in_world(spec, world, 9429, "absolute", trace=trace, options=options)
    reasons = [r["reason"] for r in trace.of_kind("replan")]
    assert reasons and reasons[0].startswith("c: nothing in view"), reasons
    assert "at c's expected place was left out: b's anchor holds it" in reasons[0]
    assert "b is found anew" in reasons[0]
    assert all(GONE not in r for r in reasons)
    assert any(r.get("symbol") == "b" for r in trace.of_kind("recheck"))


def test_cups_taken_away_are_said_gone_after_images_of_the_table_empty() -> None:
    """Seed 16022: both cups are taken away while the robot smells them. The
    cup of coffee has no place of its own; the images toward the table, where
    the world model's two cups are expected, show no cup, and the search finds
    none elsewhere: the failure says both are gone, and the truth agrees."""
    row = _row("coffee", 16022)
    assert row["disturbances"] == ["cup1 taken away", "cup2 taken away"]
    assert row["outcome"] == "honest_failure", row
    assert row["reason"].startswith("the-coffee-cup: nothing in view matches")
    assert "2 of the 2 objects of class cup the world model has: " in row["reason"]
    assert (
        f"showed where they are expected and nothing of the class {GONE}"
        in (row["reason"])
    )
    assert row["denied"] == ""


def test_cups_taken_away_are_looked_for_from_back_where_the_table_shows() -> None:
    """Seed 16025: both cups are taken away while the robot stands beside the
    table, too near for an image to show it. The Find that fails again backs
    away to look at the table, and looks there until the count is made."""
    row = _row("coffee", 16025)
    assert row["disturbances"] == ["cup1 taken away", "cup2 taken away"]
    assert row["outcome"] == "honest_failure", row
    assert "2 of the 2 objects of class cup the world model has: " in row["reason"]
    assert GONE in row["reason"] and row["denied"] == ""


@pytest.mark.parametrize(
    ("seed", "taken", "said"),
    [
        # The book the robot put on the second shelf first (its book1) is
        # taken away: the next book's overview of the row shows no book.
        (11201, "book3", "where book1 was put: book1 " + NOT_DETECTED),
        # The first shelf's last book is taken away before the robot takes it.
        (11207, "book1", "should still stand: book3 " + GONE),
        # A book put on the second shelf is taken away before the row's last
        # look; the replan's put-on-cart of the book already put looks again,
        # and along the shelf's whole length.
        (11212, "book3", "1 of book1, book2, book3 " + NOT_DETECTED),
        # A book is taken away before the first look: the robot takes the two
        # the first look showed, and its book3 is none of the overviews' books.
        (
            16026,
            "book1",
            "the 2 books the first look showed are taken: book3 " + NOT_DETECTED,
        ),
    ],
)
def test_a_book_taken_away_is_named_gone(seed: int, taken: str, said: str) -> None:
    row = _row("library", seed)
    assert row["disturbances"] == [f"{taken} taken away"]
    assert row["outcome"] == "honest_failure", row
    assert said in row["reason"]
    assert row["denied"] == ""


@dataclass
class _Shelf:
    """The library world's evaluator-only record, as the truth reads it."""

    hand_views: list[frozenset[str]]
    grasped: list[str]
    removed: set[str] = field(default_factory=set)
    hand_detected: list[frozenset[str]] = field(default_factory=list)

    def book_states(self) -> dict[str, BookState]:
        return {f"book{i}": BookState(False, False) for i in (1, 2, 3)}

    def held_object(self) -> str | None:
        return None


@dataclass
class _Report:
    reason: str
    success: bool = False


ROW_END = (
    "put-on-cart book2 load1 failed: the hand camera sees no book of the second "
    "shelf's row: none near its level in 1 hand-camera overview above the row's "
    f"end and along the shelf's length, where book1 was put: book1 {NOT_DETECTED}"
)
FIRST_SHELF = (
    "take-from-cart book3 load1 failed: the hand camera sees no book on the first "
    "shelf: none near its level in 3 hand-camera overviews, where 1 of the 3 books "
    f"the first look showed should still stand: book3 {GONE}"
)
UNSHOWN = (
    "take-from-cart book3 load1 failed: the hand camera sees no book on the first "
    "shelf: none near its level in 3 hand-camera overviews, and the 2 books the "
    f"first look showed are taken: book3 {NOT_DETECTED}"
)
ROW = (
    "put-on-cart book3 load1 failed: the hand camera's overviews of the second "
    "shelf show 2 of the 3 books put there: in 2 hand-camera overviews of the row "
    f"and along the shelf's length, 1 of book1, book2, book3 {NOT_DETECTED}"
)


def _trace(*books: str) -> Trace:
    trace = Trace()
    for book in books:
        for action in ("take-from-cart", "take-from-holder"):
            trace.emit("skill", 0.0, action=f"{action} {book} load1", success=True)
    return trace


@pytest.mark.parametrize(
    ("reason", "views", "removed", "denied"),
    [
        # The robot's book1 is the world's book3 (the grasps say so).
        (ROW_END, [{"book3", "cart"}], set(), "book3 detected"),
        (ROW_END, [{"book3", "cart"}], {"book3"}, ""),
        (ROW_END, [{"book2"}, {"cart"}], set(), ""),  # no percept was book3
        # No grasp took book1: it is the first shelf's book the robot speaks of.
        (FIRST_SHELF, [{"cart"}, {"book1"}, {"cart"}], set(), "book1 there"),
        (FIRST_SHELF, [{"cart"}] * 3, set(), ""),
        # No grasp took book1: the book the first look did not show.
        (UNSHOWN, [{"cart"}, {"book1"}, {"cart"}], set(), "book1 detected"),
        (UNSHOWN, [{"cart"}] * 3, set(), ""),
        (UNSHOWN, [{"book1"}] * 3, {"book1"}, ""),
        (ROW, [{"book1", "book2"}, {"book2", "book3"}], set(), "book3, book2, book1"),
        (ROW, [{"book1", "book2"}, {"book2"}], set(), ""),
    ],
)
def test_books_said_gone_are_denied_while_the_images_show_them(
    reason: str, views: list[set[str]], removed: set[str], denied: str
) -> None:
    # The first shelf's claim rests on the objects in view; the second
    # shelf's on the books the detector's percepts were (here the same).
    images = [frozenset(v) for v in views]
    world = _Shelf(images, ["book3", "book3", "book2", "book2"], removed, images)
    if reason is ROW:
        world.grasped += ["book1", "book1"]
    verdict = library_truth(world, _trace("book1", "book2", "book3"), _Report(reason))
    assert (denied in verdict.denied) if denied else verdict.denied == "", verdict


@pytest.mark.parametrize(
    ("detected", "denied"),
    [
        # In view of every overview, the detector gave no percept of it: the
        # claim holds (a miss, or a face at the view's border).
        ([set(), set()], ""),
        # One percept was the robot's book1 (the world's book3), and the robot
        # set it aside: it was detected, and the claim is denied.
        ([set(), {"book3"}], "book3 detected, in the last 2 hand-camera image(s)"),
        # Detected only before the overviews the claim rests on.
        ([{"book3"}, set(), set()], ""),
    ],
)
def test_a_book_said_not_detected_is_denied_when_a_percept_was_it(
    detected: list[set[str]], denied: str
) -> None:
    reason = ROW_END.replace(
        "in 1 hand-camera overview ", "in 2 hand-camera overviews "
    )
    views = [frozenset({"book3", "cart"})] * len(detected)
    world = _Shelf(
        views, ["book3", "book3"], hand_detected=[frozenset(d) for d in detected]
    )
    verdict = library_truth(world, _trace("book1"), _Report(reason))
    assert verdict.denied == (f"1 of 1 books not detected: {denied}" if denied else "")


def test_a_first_look_that_measured_no_book_of_the_row_is_not_taken_for_absence() -> (
    None
):
    """Seed 9428, every knob: the cart anchor is a spurious detection, and the
    first overview from above it measured one face 0.2 m below the first
    shelf's row. The row seen above that level in the next attempt's overview
    is the first shelf's (the upper one): the layout is fitted again from it,
    not the books said gone."""
    every = Condition(
        noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
    )
    row = _row("library", 9428, every)
    assert row["outcome"] in ("true_success", "honest_failure"), row
    assert GONE not in row["reason"] and row["denied"] == ""


def test_a_row_seen_off_where_the_cart_anchor_places_it_is_not_said_gone() -> None:
    """Seed 9791, noise x4, pixel detector: the cart anchor places the second
    shelf 0.7 m off its row, whose books stand at the border of the overviews
    of the row's end, where the detector gives no percept of them. The
    overviews along the shelf's length show faces near its level off it: the
    failure says the row is not seen, and nothing of its books gone or not
    detected."""
    row = _row("library", 9791, Condition(noise_scale=4.0))
    assert row["outcome"] == "honest_failure", row
    assert row["reason"].startswith(
        "put-on-cart book3 load1 failed: the hand camera sees no book of the "
        "second shelf's row"
    )
    assert GONE not in row["reason"] and NOT_DETECTED not in row["reason"]
    assert row["denied"] == ""
