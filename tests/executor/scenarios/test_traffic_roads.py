"""The road knowledge of the traffic scenario: the topology veto and the bridge exit."""

import doctest
import importlib

import numpy as np
import pytest

import anchoring
from executor.scenarios.traffic.roads import (
    BridgeExit,
    RoadMap,
    RoadMapError,
    RoadTopology,
    axis_difference,
)
from executor.symbols import symbol_table
from worlds.traffic import DESCRIPTIONS, GROUNDING, ROAD_GRAPH, ROADS

TABLE = symbol_table(GROUNDING, DESCRIPTIONS)
ROAD_MAP = RoadMap.from_graph(ROAD_GRAPH, ROADS)


def car_percept(pid, x, y, axis, length=4.6, width=1.9, t=0.0, visible=None, sd=0.1):
    """A red car seen from above: ``axis`` is its long axis (degrees mod 180).

    ``visible`` is the share of its outline that shows (no attribute: None);
    ``sd`` its position's standard deviation per axis (m).
    """
    along_x = axis_difference(axis, 0.0) < 45.0
    w, h = (length, width) if along_x else (width, length)
    shown = {} if visible is None else {"visible_fraction": visible}
    return anchoring.Percept(
        pid,
        "camera",
        t,
        {
            "hue": 1.0,
            "saturation": 0.85,
            "value": 0.75,
            "size": max(w, h),
            "width": w,
            "height": h,
            "yaw": axis,
            anchoring.POSITION: np.array([x, y, 0.0]),
            **shown,
        },
        {anchoring.POSITION: np.eye(3) * sd**2},
    )


def anchored(symbol, x, y, vx=5.0, vy=0.0, t=0.0):
    """An anchor of ``symbol`` at (x, y) moving at (vx, vy), as Track leaves it."""
    manager = anchoring.Anchoring(TABLE.grounding)
    found = manager.find(
        symbol, TABLE.description(symbol), [car_percept("p", x, y, 0.0, t=t)]
    )
    assert isinstance(found, anchoring.Anchor)
    state = found.state
    x_state = np.array(state.x)
    x_state[3:5] = (vx, vy)
    return found.evolve(state=anchoring.SpatialState(x_state, state.P))


def test_the_twin_on_the_bridge_is_vetoed_for_car1():
    veto = RoadTopology(ROAD_MAP)
    # Right over car1's road, where car1 would be, but lying north-south.
    reason = veto(anchored("car1", -0.5, 0.0), car_percept("twin", 0.6, 0.3, 89.0))
    assert reason is not None
    assert "car1 is on the lower road" in reason
    assert "upper road" in reason and "shared nodes" in reason


@pytest.mark.parametrize("constrained", [True, False])
def test_track_refuses_the_twin_only_with_the_constraint(constrained):
    constraints = (RoadTopology(ROAD_MAP),) if constrained else ()
    manager = anchoring.Anchoring(
        TABLE.grounding,
        find_params=anchoring.FindParams(velocity_std=15.0),
        constraints=constraints,
    )
    manager.find("car1", TABLE.description("car1"), [car_percept("c0", -2.0, 0.0, 0.0)])
    manager.track_all([car_percept("c1", -1.5, 0.0, 0.0, t=0.1)], 0.1)
    # car1 is under the deck now; its twin shows where car1 would be.
    out = manager.track_all([car_percept("twin", -1.0, 0.1, 90.0, t=0.2)], 0.1)["car1"]
    if constrained:
        assert out.percept_id is None and len(out.vetoes) == 1
        assert out.anchor.status is anchoring.AnchorStatus.PREDICTED
    else:
        assert out.percept_id == "twin" and not out.vetoes


def test_car1_itself_is_accepted_along_its_road():
    veto = RoadTopology(ROAD_MAP)
    assert (
        veto(anchored("car1", -10.0, 0.0), car_percept("c", -9.5, 0.2, 178.0)) is None
    )


def test_a_half_hidden_car_gives_no_axis_and_is_not_vetoed():
    veto = RoadTopology(ROAD_MAP)
    # Coming out from under the deck: a compact region whose axis means nothing.
    stub = car_percept("stub", 5.6, 0.4, 90.0, length=2.0, width=1.7)
    assert veto.along(stub) == {"lower"}
    assert veto(anchored("car1", 5.0, 0.0), stub) is None


def test_a_compact_region_where_the_roads_cross_is_either_cars():
    veto = RoadTopology(ROAD_MAP)
    # Right where the bridge passes over car1's road, a region with no axis:
    # car2 on the deck above car1 looks the same (noise x3, seeds 20 and 32).
    stub = car_percept("stub", 0.5, -0.6, 0.0, length=2.0, width=1.7)
    assert veto.along(stub) == {"lower", "upper"}
    reason = veto(anchored("car1", 0.0, 0.0), stub)
    assert reason is not None and "crosses it at another level" in reason
    assert veto(anchored("car2", 0.0, -2.0, 0.0, 5.0), stub) is not None


def test_car2_may_not_take_car1s_percept_either():
    veto = RoadTopology(ROAD_MAP)
    reason = veto(
        anchored("car2", 0.0, -2.0, 0.0, 5.0), car_percept("c1", -2.0, 0.0, 0.0)
    )
    assert reason is not None and reason.startswith("car2 is on the upper road")


def test_a_region_lying_across_car1s_road_is_vetoed():
    veto = RoadTopology(ROAD_MAP)
    # On the lower road, 1.8 m to the side, its long axis north-south; the
    # upper road is 4.2 m away: the region lies along no road.
    across = car_percept("fp", -4.2, -1.8, 92.0, length=5.7)
    assert veto.along(across) == frozenset()
    reason = veto(anchored("car1", -4.4, -0.4), across)
    assert reason is not None and "lies across it (axis 92°)" in reason


def test_a_region_far_from_every_road_is_not_vetoed():
    veto = RoadTopology(ROAD_MAP)
    # A monocular placement error can put car1 itself 5 m off its road.
    far = car_percept("c", 36.0, 5.0, 170.0)
    assert veto.along(far) == frozenset()
    assert veto(anchored("car1", 35.5, 0.0), far) is None


def test_find_leaves_out_a_percept_a_constraint_vetoes():
    manager = anchoring.Anchoring(
        TABLE.grounding, constraints=(RoadTopology(ROAD_MAP),)
    )
    events = []
    manager.subscribe(events.append, [anchoring.EventKind.VETOED])
    across = car_percept("fp", -30.0, 1.5, 90.0, length=5.0)
    car = car_percept("car", -28.0, 0.3, 2.0)
    prior = anchoring.SpatialPrior(np.array([-30.0, 1.5, 0.0]), np.eye(3) * 100.0)
    found = manager.find("car1", TABLE.description("car1"), [across, car], prior=prior)
    assert isinstance(found, anchoring.Anchor) and found.percept is not None
    assert found.percept.id == "car"
    assert [e.detail.percept_id for e in events] == ["fp"]
    alone = manager.find("car1", TABLE.description("car1"), [across], prior=prior)
    assert isinstance(alone, anchoring.NotFound)


def test_symbols_the_map_does_not_place_are_never_vetoed():
    roads = RoadMap.from_graph(ROAD_GRAPH, {})
    assert (
        RoadTopology(roads)(anchored("car1", 0.0, 0.0), car_percept("t", 0, 0, 90.0))
        is None
    )


CROSSING = {
    "nodes": {
        "w": {"xy": (-50.0, 0.0)},
        "x": {"xy": (0.0, 0.0)},
        "e": {"xy": (50.0, 0.0)},
        "s": {"xy": (0.0, -50.0)},
        "n": {"xy": (0.0, 50.0)},
    },
    "edges": [
        {"from": "w", "to": "x", "road": "main"},
        {"from": "x", "to": "e", "road": "main"},
        {"from": "s", "to": "x", "road": "side"},
        {"from": "x", "to": "n", "road": "side"},
    ],
}


@pytest.mark.parametrize(("y", "vetoed"), [(3.0, False), (20.0, True), (-20.0, True)])
def test_cars_may_change_road_at_a_shared_node_only(y, vetoed):
    roads = RoadMap.from_graph(CROSSING, {"car1": "main"})
    assert roads.shared_nodes("main", "side") == {"x"}
    reason = RoadTopology(roads)(
        anchored("car1", 0.0, 0.0), car_percept("c", 0.0, y, 90.0)
    )
    assert (reason is not None) is vetoed


def test_the_roads_are_read_from_the_world_tables():
    assert ROAD_MAP.roads == {"lower", "upper"}
    assert ROAD_MAP.shared_nodes("lower", "upper") == frozenset()
    edge = ROAD_MAP.edge("west", "under-bridge")
    assert edge.length == pytest.approx(40.0)
    (bridge,) = ROAD_MAP.bridges
    assert bridge.hidden_span(edge) == pytest.approx((36.0, 40.0))
    assert bridge.hidden_span(ROAD_MAP.edge("under-bridge", "east")) == pytest.approx(
        (0.0, 4.0)
    )


@pytest.mark.parametrize(
    ("graph", "roads", "message"),
    [
        (
            {"nodes": {}, "edges": [{"from": "a", "to": "b", "road": "r"}]},
            {},
            "unknown node",
        ),
        (ROAD_GRAPH, {"car1": "middle"}, "unknown road"),
        ({"edges": []}, {}, "malformed"),
        (
            {
                "nodes": {"a": {"xy": (0, 0)}},
                "edges": [{"from": "a", "to": "a", "road": "r"}],
            },
            {},
            "no length",
        ),
    ],
)
def test_bad_road_graphs_are_named(graph, roads, message):
    with pytest.raises(RoadMapError, match=message):
        RoadMap.from_graph(graph, roads)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"lateral_tolerance": 0.0},
        {"axis_tolerance": 90.0},
        {"crossing_radius": float("nan")},
    ],
)
def test_topology_parameter_checks_fire(kwargs):
    with pytest.raises(ValueError):
        RoadTopology(ROAD_MAP, **kwargs)


def test_a_car_under_the_bridge_reappears_at_its_far_end():
    hook = BridgeExit(ROAD_MAP)
    anchor = anchored("car1", -3.0, 0.0, vx=5.0, t=5.0)  # remembered size 4.6 m
    mean, cov = hook(anchor, 0.1)
    np.testing.assert_allclose(mean[:2], [4.0 + 2.3, 0.0], atol=1e-9)
    np.testing.assert_allclose(cov[:2, :2], np.diag([4.0, 1.0]), atol=1e-9)
    assert np.linalg.eigvalsh(cov).min() >= 0.0
    # Driving west, it comes out at the other end.
    mean, _ = hook(anchored("car1", 3.0, 0.0, vx=-5.0, t=5.0), 0.1)
    np.testing.assert_allclose(mean[:2], [-4.0 - 2.3, 0.0], atol=1e-9)


def test_the_bridge_prediction_applies_only_under_the_bridge_and_not_for_ever():
    hook = BridgeExit(ROAD_MAP)
    assert hook(anchored("car1", -15.0, 0.0), 0.1) is None  # in the open
    assert hook(anchored("car2", 0.0, -1.0, 0.0, 5.0), 0.1) is None  # on the deck
    lost = anchored("car1", -3.0, 0.0, t=5.0)
    # The span (8 m + the car's 4.6 m) takes 2.5 s at 5 m/s; patience 2 → 5 s.
    assert hook(lost, 4.9) is not None
    assert hook(lost, 5.1) is None


def test_bridge_exit_parameter_checks_fire():
    with pytest.raises(ValueError, match="along_sd"):
        BridgeExit(ROAD_MAP, along_sd=-1.0)


@pytest.mark.parametrize(
    "name",
    [
        "executor.scenarios.traffic.roads",
        "executor.scenarios.traffic.sightings",
        "executor.scenarios.traffic.metrics",
        "executor.scenarios.traffic.footprint",
    ],
)
def test_doctests(name):
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0


def test_sightings_are_kept_since_the_last_grounding_and_read_when_recent():
    from executor.scenarios.traffic.sightings import UNMATCHED, Sighting, Sightings

    log = Sightings()
    log.note("car1", 0.0, [Sighting(1.0, (-20.0, 0.1), UNMATCHED)])
    log.note("car1", 0.0, [Sighting(5.0, (-5.0, 0.0), "vetoed")])
    assert [s.time for s in log.since("car1", 0.0)] == [1.0, 5.0]
    assert [s.time for s in log.since("car1", 0.0, after=4.0)] == [5.0]
    assert log.since("car1", 6.0) == ()  # grounded again since: none
    log.note("car1", 6.0, [])
    assert log.since("car1", 0.0) == () and log.since("car2", 0.0) == ()
