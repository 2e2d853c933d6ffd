"""Find without a prior searches; a prior is a hint; claims hold on look-alikes only."""

import math

import numpy as np
import pytest

import worlds
from executor.configuration import AnchoringConfig, SearchParams
from executor.core.config import ExecutorConfig
from executor.double import ScriptedObject, ScriptedWorld
from executor.errors import SetupError
from executor.resolution import ResolutionError
from executor.resolution.explore import Coverage
from executor.resolution.priors import Expected, Region
from executor.resolution.resolver import Resolver
from executor.symbols import symbol_table
from executor.trace import Trace

HUE = {"red": 5.0, "green": 120.0, "blue": 225.0}
GROUNDING = {
    "box": {
        colour: {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (hue - 20.0, hue - 10.0, hue + 10.0, hue + 20.0),
            "period": 360.0,
        }
        for colour, hue in HUE.items()
    }
}
DESCRIPTIONS = {
    "rbox": {"type": "box", "predicates": frozenset({"red"})},
    "gbox": {"type": "box", "predicates": frozenset({"green"})},
    "bbox": {"type": "box", "predicates": frozenset({"blue"})},
    "p": {"type": "box", "predicates": frozenset({"red"})},
    "q": {"type": "box", "predicates": frozenset({"red"})},
}


def scene(*boxes: tuple[str, str, float, float], **kwargs) -> ScriptedWorld:
    """Return boxes (name, colour, x, y) on the double."""
    return ScriptedWorld(
        [
            ScriptedObject(name, "box", (x, y, 0.5), {"hue": HUE[colour]})
            for name, colour, x, y in boxes
        ],
        **kwargs,
    )


def resolver(world, expected=None, search=None, trace=None) -> Resolver:
    config = AnchoringConfig(search=search or SearchParams())
    table = symbol_table(GROUNDING, DESCRIPTIONS)
    return Resolver(world, table, "absolute", trace or Trace(), expected, config)


def searched(trace: Trace) -> list[str]:
    return [r["detail"] for r in trace.records if r.get("operation") == "search"]


def test_a_symbol_behind_the_robot_is_found_by_looking_around() -> None:
    world = scene(("gbox", "green", -2.0, 0.3))
    trace = Trace()
    anchor = resolver(world, trace=trace).resolve("gbox")
    assert np.allclose(anchor.position[:2], (-2.0, 0.3), atol=1e-6)
    looks = searched(trace)
    assert looks and all("looking around" in why for why in looks)
    assert len(looks) <= 5  # six headings of 60 degrees, the first one already seen


def test_what_was_seen_while_looking_for_one_is_where_the_next_is_looked_for() -> None:
    # Both are behind; the search for gbox sees bbox beside it. Back at the start
    # heading, bbox is looked for where it was seen: one turn, no look around.
    world = scene(("gbox", "green", -2.0, 0.2), ("bbox", "blue", -2.0, -0.2))
    trace = Trace()
    run = resolver(world, trace=trace)
    run.resolve("gbox")
    world.apply(worlds.MoveTo(worlds.Pose2D(0.0, 0.0, 0.0)))
    run.robot_moved()
    before = len(searched(trace))
    images = world.counters.camera["box"]
    anchor = run.resolve("bbox")
    assert np.allclose(anchor.position[:2], (-2.0, -0.2), atol=1e-6)
    assert len(searched(trace)) == before  # no search: a turn toward the sighting
    assert world.counters.camera["box"] - images == 2  # the view here, the turn's
    assert abs(math.remainder(world.pose_belief().yaw - math.pi, math.tau)) < 0.2


def test_a_search_drives_to_unexplored_space_when_looking_around_fails() -> None:
    # Ahead but beyond what the camera sees, so not in the look around; of the
    # viewpoints that see as much unexplored space, the one ahead is taken.
    world = scene(("gbox", "green", 4.2, 0.0), camera_range=3.0)
    trace = Trace()
    params = SearchParams(range_m=3.0, area_m=5.0, hop_m=1.5, moves=2, images=20)
    anchor = resolver(world, search=params, trace=trace).resolve("gbox")
    assert np.allclose(anchor.position[:2], (4.2, 0.0), atol=1e-6)
    assert any("unexplored" in why for why in searched(trace))


def test_a_search_stops_at_its_budget_and_says_what_it_did() -> None:
    world = scene(("rbox", "red", 3.0, 0.0))
    params = SearchParams(images=4, moves=1)
    run = resolver(world, search=params)
    before = len(world.commands)
    with pytest.raises(ResolutionError, match=r"searched: 4 image\(s\), 0 drive"):
        run.resolve("gbox")
    assert len(world.commands) - before <= 1 + params.images + params.moves


def test_a_symbol_in_view_is_found_without_a_search() -> None:
    world = scene(("gbox", "green", 3.0, 0.0))
    trace = Trace()
    resolver(world, trace=trace).resolve("gbox")
    assert world.commands == [] and searched(trace) == []


def test_a_box_beside_another_symbols_anchor_is_found_when_it_fits_better() -> None:
    # 0.2 m apart: inside the red anchor's claim, but red does not fit a green box.
    world = scene(("rbox", "red", 3.0, 0.0), ("gbox", "green", 3.0, 0.2))
    run = resolver(world)
    run.resolve("rbox")
    anchor = run.resolve("gbox")
    assert np.allclose(anchor.position[:2], (3.0, 0.2), atol=1e-6)


def test_a_look_alike_at_another_anchor_is_left_out_and_the_message_says_why() -> None:
    world = scene(("t0", "red", 3.0, 0.0))
    run = resolver(world, search=SearchParams(images=0))
    run.resolve("p")
    with pytest.raises(ResolutionError) as error:
        run.resolve("q")
    message = str(error.value)
    assert "a percept matching 1.00 was left out" in message
    assert "p's anchor places its object there" in message


def test_a_prior_with_its_own_sigma_or_a_region_admits_what_it_covers() -> None:
    world = scene(("gbox", "green", 3.0, 0.6), ("rbox", "red", 3.0, -0.6))
    for prior in (((3.0, 0.0), 0.5), Region((2.5, -1.0), (3.5, 1.0))):
        run = resolver(world, expected={"gbox": prior})
        assert np.allclose(run.resolve("gbox").position[:2], (3.0, 0.6), atol=1e-6)


def test_a_prior_is_a_hint_a_unique_match_elsewhere_in_view_is_taken() -> None:
    world = scene(("gbox", "green", 3.0, 0.6))
    run = resolver(world, expected={"gbox": (3.0, -0.6)})  # 1.2 m off, sigma 0.2
    assert np.allclose(run.resolve("gbox").position[:2], (3.0, 0.6), atol=1e-6)


def test_a_look_alike_outside_the_prior_is_not_taken() -> None:
    # p and q look alike: only the prior tells them apart, so the one in view,
    # far from where p is expected, may be q.
    world = scene(("t0", "red", 3.0, 0.6))
    run = resolver(world, expected={"p": (3.0, -0.8)})
    with pytest.raises(ResolutionError, match="expected near"):
        run.resolve("p")


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("here", "got 'here'"),
        (((1.0, 2.0), -0.1), "sigma must be > 0"),
        ((1.0, 2.0, 3.0, 4.0), r"\(x, y\)"),
        (((1.0, math.nan), 0.2), "finite"),
    ],
)
def test_a_malformed_prior_is_a_setup_error_naming_the_symbol(value, message) -> None:
    with pytest.raises(SetupError, match=rf"expected\['gbox'\].*{message}"):
        ExecutorConfig(expected={"gbox": value})


def test_region_and_search_parameters_check_themselves() -> None:
    with pytest.raises(ValueError, match="below its low"):
        Region((1.0, 1.0), (0.0, 2.0))
    with pytest.raises(ValueError, match="near_m < range_m"):
        SearchParams(near_m=5.0, range_m=4.0)
    with pytest.raises(ValueError, match="budgets"):
        SearchParams(images=-1)
    assert Expected.of((1, 2)).mean == (1.0, 2.0)


def test_the_next_viewpoint_faces_the_most_unexplored_space() -> None:
    params = SearchParams(area_m=4.0, range_m=2.0, hop_m=1.5)
    cover = Coverage(params, (0.0, 0.0))
    for k in range(8):  # everything around the start, out to 2 m
        cover.mark(worlds.Pose2D(0.0, 0.0, k * math.tau / 8))
    assert cover.unseen(0.0, 0.0) == 0
    view = cover.viewpoint(worlds.Pose2D(0.0, 0.0, 0.0))
    assert view is not None and math.hypot(view.x, view.y) == pytest.approx(1.5)
    # it faces away from the start, toward the space beyond what was covered
    assert math.cos(view.yaw - math.atan2(view.y, view.x)) > 0.9


def test_messages_print_plain_numbers() -> None:
    world = scene(("t0", "red", 3.0, 0.6))
    run = resolver(world, expected={"p": np.array([3.0, -0.8])})
    with pytest.raises(ResolutionError) as error:
        run.resolve("p")
    assert "np." not in str(error.value) and "(3.00, -0.80)" in str(error.value)
    grasp = worlds.Grasp(np.array([1.5, 2.0, 0.5]))
    assert "np." not in repr(grasp) and grasp.robot_point == (1.5, 2.0, 0.5)
