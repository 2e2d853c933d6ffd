"""A car seen whole from above is elongated: the footprint veto of the traffic run."""

import pytest

import anchoring
from executor.scenarios.traffic.footprint import WholeFootprint
from tests.executor.scenarios.test_traffic_roads import TABLE, car_percept


def region(pid, x, width, height, visible=1.0, t=0.0):
    """A red region on the lower road, ``width`` by ``height`` m in the image."""
    return car_percept(pid, x, 0.0, 0.0, width, height, t, visible=visible, sd=0.5)


def tracked_car1():
    """car1's anchor after two whole sightings, driving east at 5 m/s."""
    manager = anchoring.Anchoring(
        TABLE.grounding,
        find_params=anchoring.FindParams(velocity_std=15.0),
        constraints=(WholeFootprint({"car1", "car2"}),),
    )
    manager.find("car1", TABLE.description("car1"), [region("c0", -12.0, 4.6, 1.9)])
    manager.track_all([region("c1", -11.5, 4.5, 1.9, t=0.1)], 0.1)
    return manager


def test_track_refuses_a_compact_whole_region_where_car1_is_predicted():
    manager = tracked_car1()
    patch = region("patch", -11.2, 3.4, 2.5, t=0.2)  # seed 9668's patch, 3.4 x 2.5 m
    out = manager.track_all([patch], 0.1)["car1"]
    assert out.percept_id is None and len(out.vetoes) == 1
    assert "compact (3.4 m by 2.5 m)" in out.vetoes[0].reason
    assert out.anchor.status is anchoring.AnchorStatus.PREDICTED


def test_track_takes_car1_whole_and_car1_half_hidden():
    manager = tracked_car1()
    out = manager.track_all([region("c2", -11.0, 4.4, 2.0, t=0.2)], 0.1)["car1"]
    assert out.percept_id == "c2" and not out.vetoes
    # Coming out from under the deck: compact, its outline hidden in part.
    stub = region("stub", -10.5, 2.4, 1.9, visible=0.7, t=0.3)
    assert WholeFootprint({"car1"})(out.anchor, stub) is None


def test_only_the_cars_named_are_constrained_and_only_regions_that_say_their_outline():
    rule = WholeFootprint({"car1"})
    patch = region("patch", 0.0, 3.0, 3.0)
    assert rule(tracked_car1()["car1"], patch) is not None
    bare = anchoring.Percept("bare", "camera", 0.0, {"width": 3.0, "height": 3.0})
    assert rule(tracked_car1()["car1"], bare) is None
    assert WholeFootprint({"car2"})(tracked_car1()["car1"], patch) is None


@pytest.mark.parametrize(
    "kwargs", [{"min_elongation": 1.0}, {"whole": 1.2}, {"whole": 0.0}]
)
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        WholeFootprint({"car1"}, **kwargs)
