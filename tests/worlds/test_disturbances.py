"""A person who changes the scene unseen: when, what, and never in the robot's view."""

import math
from pathlib import Path

import numpy as np
import pytest

from worlds import (
    CameraRequest,
    Faults,
    MoveTo,
    NoseRequest,
    Pose2D,
    UserMoveObject,
    UserMoveRobot,
    UserRemoveObject,
    UserSwapObjects,
    Wait,
    make_world,
)
from worlds.disturbances import MOVE_RANGE, Person, look_alikes
from worlds.knobs import markdown

ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_lists_the_knob_table() -> None:
    assert markdown() in (ROOT / "worlds" / "README.md").read_text(encoding="utf-8")


def test_disturb_none_changes_nothing() -> None:
    with (
        make_world("coffee", seed=3) as a,
        make_world("coffee", seed=3, faults=Faults(disturb="none")) as b,
    ):
        for w in (a, b):
            w.apply(MoveTo(Pose2D(0.4, 0.2, 0.0)))
        pa, pb = a.sense(CameraRequest("cup")), b.sense(CameraRequest("cup"))
        assert [p.position for p in pa] == [p.position for p in pb]
        assert a.disturbances == b.disturbances == ()


def test_the_number_of_disturbances_is_poisson_with_the_rate() -> None:
    counts = [
        len(Person("move", 1.5, 4.0, np.random.default_rng((seed, 7))).due)
        for seed in range(2000)
    ]
    assert np.mean(counts) == pytest.approx(1.5, abs=0.08)
    assert Person("none", 5.0, 4.0, np.random.default_rng(0)).due == []
    due = Person("swap", 20.0, 4.0, np.random.default_rng(1)).due
    assert due == sorted(due) and 0.0 <= min(due) and max(due) <= 4.0


def _disturbed(kind: str, seed: int) -> tuple[list, dict]:
    """Look, go before cup1 and look at it, wait; return what a person did."""
    faults = Faults(disturb=kind, disturb_rate=3.0)
    with make_world("coffee", seed=seed, faults=faults) as w:
        start = {n: w.true_position(n) for n in ("cup1", "cup2")}
        x, y, _ = start["cup1"]
        w.sense(CameraRequest("cup"))  # both cups from the start
        w.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
        w.sense(CameraRequest("cup"))  # cup1 from close by
        for _ in range(3):
            w.apply(Wait(1.0))
        after = {n: w.true_position(n) for n in ("cup1", "cup2")}
        return list(w.disturbances), {"start": start, "after": after}


def test_a_person_moves_only_what_the_last_look_did_not_show() -> None:
    moved = 0
    for seed in range(12):
        done, where = _disturbed("move", seed)
        for d in done:
            (name,) = d.objects
            # The robot stood before cup1 and looked at it: never touched.
            assert name != "cup1"
            (x0, y0, z0), (x1, y1, z1) = where["start"][name], where["after"][name]
            assert MOVE_RANGE[0] - 1e-9 <= math.hypot(x1 - x0, y1 - y0)
            assert z1 == pytest.approx(z0)  # still on the table
            moved += 1
    assert moved > 0


def test_a_swap_needs_both_look_alikes_unseen() -> None:
    for seed in range(6):
        done, _ = _disturbed("swap", seed)
        # cup1 was in the last look: the first swap came after a person stood
        # before the camera (the image since showed nothing); later ones find
        # that look standing (no image was taken since).
        assert done, seed
        assert done[0].detail.endswith("a person standing before the camera")


def test_a_person_stands_before_the_camera_then_swaps_the_look_alikes() -> None:
    faults = Faults(disturb="swap", disturb_rate=1.0)
    with make_world("coffee", seed=1, faults=faults) as w:
        start = {n: w.true_position(n) for n in ("cup1", "cup2")}
        assert len(w.sense(CameraRequest("cup"))) == 2
        x, y, _ = start["cup1"]
        w.apply(MoveTo(Pose2D(x - 0.6, y, 0.0)))  # the swap is due by now
        assert w.disturbances == ()  # the last look showed both cups
        assert w.sense(CameraRequest("cup")) == ()  # a person before the camera
        assert w.disturbances == ()  # no time passed since: no swap yet
        w.apply(Wait(0.5))
        (done,) = w.disturbances
        assert done.objects == ("cup1", "cup2")
        assert (
            done.detail == "cup1 and cup2 swapped, a person standing before the camera"
        )
        assert w.true_position("cup1") == pytest.approx(start["cup2"])
        assert len(w.sense(CameraRequest("cup"))) == 2  # the person stepped away


def test_swap_move_and_remove_commands() -> None:
    with make_world("coffee", seed=0) as w:
        a, b = w.true_position("cup1"), w.true_position("cup2")
        assert w.apply(UserSwapObjects("cup1", "cup2")).success
        assert w.true_position("cup1") == pytest.approx(b)
        assert w.true_position("cup2") == pytest.approx(a)
        assert w.apply(UserMoveObject("cup1", 1.0, 0.0)).success
        assert w.true_position("cup1")[:2] == pytest.approx((1.0, 0.0))
        assert w.apply(UserRemoveObject("cup1")).success
        assert w.removed == {"cup1"}
        w.apply(MoveTo(Pose2D(0.55, 0.0, 0.0)))
        assert len(w.sense(CameraRequest("cup"))) == 1
        # Nothing is left to smell where cup1 stood.
        assert w.sense(NoseRequest())
    with pytest.raises(ValueError, match="two objects"):
        UserSwapObjects("cup1", "cup1")


def test_look_alikes_are_the_same_to_the_camera() -> None:
    with make_world("suitcase", seed=0) as w:
        spec = {n: w._lookup(n).spec for n in ("a", "b", "c")}
        assert look_alikes(spec["b"], spec["c"])  # the label does not count
        assert not look_alikes(spec["a"], spec["b"])
        assert w.swappable("b", "c") and not w.swappable("a", "c")


def test_the_same_seed_and_knobs_disturb_the_same_way() -> None:
    assert _disturbed("remove", 5)[0] == _disturbed("remove", 5)[0]


def test_a_car_is_moved_along_its_road_or_leaves_it() -> None:
    with make_world("traffic", seed=0) as w:
        (x, y, _), _ = w.car_state("car1", w.time)
        assert w.apply(UserMoveObject("car1", x + 0.5, y + 0.3)).success
        (x1, y1, _), _ = w.car_state("car1", w.time)
        assert (x1 - x, y1 - y) == pytest.approx((0.5, 0.0))
        assert not w.swappable("car1", "car2")
        assert w.apply(UserRemoveObject("car1")).success
        w.apply(Wait(0.1))
        assert w.car_state("car1", w.time)[0][2] < -50.0


@pytest.mark.parametrize("seed", range(4))
def test_a_moved_book_stays_on_the_turned_cart_it_stood_on(seed: int) -> None:
    # The cart stands turned by 90 degrees: a place within its unturned
    # footprint would leave a book in mid-air beside it.
    faults = Faults(disturb="move", disturb_rate=4.0)
    with make_world("library", seed=seed, n=3, faults=faults) as w:
        heights = {n: w.true_position(n)[2] for n in ("book1", "book2", "book3")}
        for station in ("holder", "cart", "holder", "cart"):
            w.apply(UserMoveRobot(station))  # pushes: boundaries, nothing seen
        cart = w._lookup("cart")
        frame = Pose2D(cart.position[0], cart.position[1], cart.yaw)
        hx, hy, _ = cart.spec.half_extents
        assert w.disturbances
        for d in w.disturbances:
            (name,) = d.objects
            x, y, z = w.true_position(name)
            local = frame.to_frame(np.array([[x, y, z]]))[0]
            assert abs(local[0]) <= hx and abs(local[1]) <= hy, d.detail
            assert z == pytest.approx(heights[name])
