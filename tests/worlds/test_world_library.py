import math

import numpy as np
import pytest

from worlds import (
    CameraConfig,
    CameraRequest,
    CatalogueBook,
    Grasp,
    OperateHolder,
    Place,
    ReplaceCart,
    UserMoveRobot,
    make_world,
)
from worlds.library import descriptions


def robot_frame(world, xyz) -> tuple[float, float, float]:
    return tuple(world.true_pose().to_frame(np.array([xyz], dtype=float))[0])


def test_a_replaced_cart_brings_the_next_books() -> None:
    with make_world("library", n=2, carts=2, seed=3) as world:
        books = sorted(n for n in world.object_names() if n.startswith("book"))
        assert books == ["book1", "book2"]
        old = np.array(world.true_position("cart"))
        result = world.apply(ReplaceCart())
        assert result.success, result.message
        books = sorted(n for n in world.object_names() if n.startswith("book"))
        assert books == ["book3", "book4"]
        new = np.array(world.true_position("cart"))
        assert 0.0 < np.hypot(*(new - old)[:2]) < 0.06  # about where it stood
        assert len(world.sense(CameraRequest("cart"))) == 1
        assert sorted(world.book_states()) == ["book1", "book2", "book3", "book4"]
        assert not world.book_states()["book1"].catalogued
        refused = world.apply(ReplaceCart())
        assert not refused.success and "all 2 cart(s)" in refused.message


def test_the_cart_does_not_leave_while_a_book_is_held() -> None:
    with make_world("library", n=1, carts=2, seed=0) as world:
        assert world.apply(Grasp(robot_frame(world, world.true_position("book1"))))
        refused = world.apply(ReplaceCart())
        assert not refused.success and "holds" in refused.message


def test_only_an_open_book_on_the_holder_is_catalogued() -> None:
    with make_world("library", n=1, seed=2) as world:
        assert not world.apply(CatalogueBook()).success
        assert world.apply(Grasp(robot_frame(world, world.true_position("book1"))))
        world.apply(UserMoveRobot("holder"))
        x, y, z = world.true_position("holder")
        assert world.apply(Place(robot_frame(world, (x, y, z + 0.25)))).success
        # Force-torque placing squares the book up with the holder.
        book = world._objects["book1"]
        assert book.yaw == pytest.approx(world._objects["holder"].yaw)
        assert not world.apply(CatalogueBook()).success  # still closed
        assert world.apply(OperateHolder(True)).success
        assert world.apply(CatalogueBook()).success
        state = world.book_states()["book1"]
        assert state.catalogued and not state.on_second_shelf


def test_the_user_push_takes_time() -> None:
    with make_world("library", n=1, seed=0) as world:
        world.apply(UserMoveRobot("holder"))
        far = math.dist((0.0, 0.0), (1.45, 0.45)) / world.robot_config.speed
        assert world.time == pytest.approx(far, rel=0.1)


def test_failed_acquisitions_are_counted_and_seeded() -> None:
    camera = CameraConfig(failure_probability=0.5)
    patterns = []
    for _ in range(2):
        with make_world("library", n=2, seed=7, camera=camera) as world:
            empty = [not world.sense(CameraRequest("cart")) for _ in range(20)]
            assert world.counters.camera["cart"] == 20
            assert world.counters.failed["cart"] == sum(empty)
            patterns.append(empty)
    assert patterns[0] == patterns[1] and 0 < sum(patterns[0]) < 20
    with make_world("library", n=2, seed=7) as world:
        assert all(world.sense(CameraRequest("cart")) for _ in range(5))
        assert not world.counters.failed


@pytest.mark.parametrize("bad", [-0.1, 1.0, float("nan")])
def test_failure_probability_is_checked(bad) -> None:
    with pytest.raises(ValueError, match="failure_probability"):
        CameraConfig(failure_probability=bad)


def test_library_parameters_are_checked() -> None:
    with pytest.raises(ValueError, match="1 <= carts <= 10"):
        make_world("library", n=2, carts=0)
    with pytest.raises(ValueError, match="1 <= carts <= 10"):
        descriptions(2, carts=11)
    with pytest.raises(ValueError, match="1 <= n <= 20"):
        descriptions(21)
    assert "book4" in descriptions(2, carts=2)


@pytest.mark.parametrize(
    "command", [OperateHolder(True), CatalogueBook(), ReplaceCart()]
)
def test_a_world_without_a_book_holder_refuses_its_commands(command) -> None:
    with make_world("coffee", seed=0) as world:
        result = world.apply(command)
        assert not result.success
        assert result.message == f"coffee cannot carry out {type(command).__name__}"
        with pytest.raises(TypeError, match="unknown command"):
            world.apply("open the holder")  # type: ignore[arg-type]


def test_the_run_options_bounds_are_the_worlds():
    from executor.scenarios.library import MAX_BOOKS, MAX_CARTS
    from worlds.library import scenario

    assert (MAX_BOOKS, MAX_CARTS) == (scenario.MAX_BOOKS, scenario.MAX_CARTS)
