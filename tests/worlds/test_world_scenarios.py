import math

import numpy as np
import pytest

from worlds import (
    CameraRequest,
    Grasp,
    HandCameraRequest,
    MoveTo,
    NoseRequest,
    OperateHolder,
    Place,
    Pose2D,
    UserMoveRobot,
    Wait,
    make_world,
)
from worlds.coffee import DESCRIPTIONS as COFFEE
from worlds.coffee import GROUNDING as COFFEE_G
from worlds.library import CART_NOISE, HOLDER_NOISE, descriptions, grounding
from worlds.nose import ATTRIBUTES, CHANNELS
from worlds.traffic import ROAD_GRAPH


def odour(percept) -> np.ndarray:
    return np.array([percept.attributes[a] for a in ATTRIBUTES])


def test_only_the_nose_tells_the_cups_apart() -> None:
    with make_world("coffee", seed=4) as world:
        cups = world.sense(CameraRequest("cup"))
        hues = [p.attributes["hue"] for p in cups]
        assert len(cups) == 2 and abs(hues[0] - hues[1]) < 10.0
        assert COFFEE["cup1"]["predicates"] == COFFEE["cup2"]["predicates"]
        (far,) = world.sense(NoseRequest())
        smelled = {}
        for name in ("cup1", "cup2"):
            x, y, _ = world.true_position(name)
            world.apply(MoveTo(Pose2D(x - 0.45, y, 0.0)))
            (reading,) = world.sense(NoseRequest())
            smelled[name] = odour(reading)
        coffee = smelled[world.coffee_in]
        chocolate = smelled[({"cup1", "cup2"} - {world.coffee_in}).pop()]
        assert np.all(coffee > odour(far)) and np.all(chocolate > odour(far))
        # furans and acids (coffee) against Strecker aldehydes (cocoa)
        sulphur, aldehyde, acid = (
            CHANNELS.index(c) for c in ("sulphur", "aldehyde", "acid")
        )
        assert coffee[sulphur] > chocolate[sulphur] and coffee[acid] > chocolate[acid]
        assert chocolate[aldehyde] > coffee[aldehyde]
        assert world.counters.nose == 3
    assert set(COFFEE_G["cup"]) >= {"coffee", "chocolate"}


def test_which_cup_holds_coffee_varies_with_the_seed() -> None:
    found = set()
    for seed in range(6):
        with make_world("coffee", seed=seed) as world:
            found.add(world.coffee_in)
    assert found == {"cup1", "cup2"}


def test_a_world_without_a_nose_says_so() -> None:
    with (
        make_world("suitcase", seed=0) as world,
        pytest.raises(ValueError, match="nose"),
    ):
        world.sense(NoseRequest())


@pytest.fixture(scope="module")
def library():
    with make_world("library", n=6, seed=2) as world:
        yield world


def test_library_objects_and_seed_variances(library) -> None:
    library.reset(2)
    names = set(library.object_names())
    assert names == {"cart", "holder", "table"} | {f"book{i}" for i in range(1, 7)}
    assert set(descriptions(6)) == names
    with make_world("library", n=6, seed=2, detector="oracle") as oracle:
        (cart,) = oracle.sense(CameraRequest("cart"))
        (holder,) = oracle.sense(CameraRequest("holder"))
    # The oracle reports the seed's variances, the noise it draws.
    assert np.diag(cart.position_cov).tolist()[:2] == list(CART_NOISE.position_var[:2])
    assert np.diag(holder.position_cov).tolist()[:2] == list(
        HOLDER_NOISE.position_var[:2]
    )
    # The first shelf's books are all in view from the cart station.
    assert len(library.sense(CameraRequest("book"))) == 6
    assert set(grounding(6)) == {"book", "cart", "holder", "table"}


def test_the_user_moves_the_robot_between_stations(library) -> None:
    library.reset(2)
    assert library.apply(UserMoveRobot("holder")).success
    assert library.pose_belief() == library.stations["holder"]
    truth = library.true_pose()
    assert truth != library.stations["holder"]
    nominal = library.stations["holder"]
    assert math.hypot(truth.x - nominal.x, truth.y - nominal.y) < 0.2
    assert library.time > 0.0  # the push takes its time
    with pytest.raises(ValueError, match="unknown station 'kitchen'.*cart"):
        library.apply(UserMoveRobot("kitchen"))


def test_a_book_goes_from_cart_to_holder_and_opens(library) -> None:
    library.reset(2)
    rel = library.true_pose().to_frame(np.array([library.true_position("book1")]))[0]
    fine = min(
        library.sense(HandCameraRequest("book", tuple(rel))),
        key=lambda p: np.hypot(*(np.array(p.position[:2]) - rel[:2])),
    )
    assert library.apply(Grasp(fine.position)).success
    assert (
        library.apply(OperateHolder(True)).message == "there is no book on the holder"
    )
    library.apply(UserMoveRobot("holder"))
    top = library.true_pose().to_frame(np.array([library.true_position("holder")]))[0]
    assert library.apply(Place(tuple(top + [0.0, 0.0, 0.2]))).success
    assert library.apply(OperateHolder(True)).success
    near = library.true_pose().to_frame(np.array([library.true_position("book1")]))[0]
    assert not library.apply(Grasp(tuple(near))).success  # open books stay put
    assert library.apply(OperateHolder(False)).success
    assert library.apply(Grasp(tuple(near))).success
    assert library.counters.hand_camera == {"book": 1}
    # Task 5: back at the cart, onto the second shelf.
    library.apply(UserMoveRobot("cart"))
    shelf = np.array([[*library.second_shelf, 0.6]])
    target = library.true_pose().to_frame(shelf)[0]
    assert library.apply(Place(tuple(target))).success
    assert library.true_position("book1")[2] == pytest.approx(0.43 + 0.11)


@pytest.mark.parametrize("n", [0, -3, 21])
def test_book_counts_out_of_range_are_rejected(n: int) -> None:
    with pytest.raises(ValueError, match="1 <= n <= 20"):
        make_world("library", n=n)


def test_car1_vanishes_under_the_bridge_as_car2_appears_on_it() -> None:
    with make_world("traffic", seed=1) as world:
        world.apply(MoveTo(Pose2D(0.0, 0.0, 0.0)))  # hover over the bridge
        world.apply(Wait(world.meet_time - world.time))
        (percept,) = world.sense(CameraRequest("car"))
        # Car 2 shows where car 1 would have been: the monocular camera cannot
        # tell that it is up on the deck.
        car1_expected = world.car_state("car1", world.time)[0]
        helicopter = world.true_pose()
        rel = helicopter.inverse().compose(Pose2D(*car1_expected[:2], 0.0))
        assert (
            math.hypot(percept.position[0] - rel.x, percept.position[1] - rel.y) < 1.5
        )
        assert abs(percept.position[2]) < 0.5
        world.apply(Wait(2.5))
        assert len(world.sense(CameraRequest("car"))) == 2


def test_the_roads_share_no_node() -> None:
    roads: dict[str, set[str]] = {}
    for edge in ROAD_GRAPH["edges"]:
        roads.setdefault(edge["road"], set()).update((edge["from"], edge["to"]))
    assert roads["lower"].isdisjoint(roads["upper"])


def test_the_helicopter_cannot_grasp() -> None:
    with make_world("traffic", seed=0) as world:
        result = world.apply(Grasp((0.0, 0.0, 0.0)))
    assert not result.success and "no manipulator" in result.message


def test_missing_pddl_is_named(tmp_path) -> None:
    with make_world("clutter", n=1, seed=0) as world:
        with pytest.raises(FileNotFoundError, match="clutter.*domain.pddl"):
            world.pddl_files()
