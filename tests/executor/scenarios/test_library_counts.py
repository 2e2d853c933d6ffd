"""The counting rules of Table I on the scripted double (no simulator, fast).

The library's task steps run with their declared needs (``executor.scenarios.library.skills.NEEDS``)
against a double holding a cart and a holder; the skills only succeed (the user's
move is the real skill), so what is counted is the resolver's work alone.
"""

import math

import pytest

import worlds
from executor.configuration import AnchoringConfig
from executor.double import ScriptedObject, ScriptedWorld
from executor.runner import PlanCache
from executor.scenarios.library.skills import ARITY, NEEDS, LibrarySkills
from executor.skills import Needs, Skill, SkillResult
from executor.symbols import symbol_table
from tests.executor import cases
from worlds.library import descriptions, grounding
from worlds.library.problem_pddl import library_problem
from worlds.library.scenario import book_names

STATIONS = {
    "cart": worlds.Pose2D(0.0, 0.0, -0.6),
    "holder": worlds.Pose2D(1.45, 0.45, -1.75),
}


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


@pytest.fixture(scope="module")
def domain() -> str:
    from executor.scenarios_pddl import scenario_files

    return scenario_files("library")[0].read_text(encoding="utf-8")


def double(**kwargs) -> ScriptedWorld:
    world = ScriptedWorld(
        [
            ScriptedObject("c", "cart", (0.6, -0.8, 0.77), {"hue": 225.0}),
            ScriptedObject("h", "holder", (1.6, -0.2, 0.7), {"hue": 2.0}),
        ],
        fov_deg=80.0,
        stations=STATIONS,
        **kwargs,
    )
    world.apply(worlds.UserMoveRobot("cart"))  # the robot starts at the cart
    return world


def succeed(ctx, call) -> SkillResult:
    return SkillResult(True)


def replace(ctx, call) -> SkillResult:
    ctx.world.move_object("c", 0.62, -0.79)  # a new cart, about where the old one was
    return SkillResult(True, replaced=("cart",))


def skills(needs: dict[str, Needs]) -> dict[str, Skill]:
    runs = {name: succeed for name in needs}
    runs["user-moves-robot"] = LibrarySkills().user_moves_robot
    runs["replace-cart"] = replace
    return {
        name: Skill(run, arity=ARITY.get(name, 1), needs=needs[name])
        for name, run in runs.items()
    }


def run(mode, n, plans, domain, *, carts=1, needs=NEEDS, world=None):
    world = world or double()
    table = symbol_table(grounding(n), descriptions(n, carts))
    plan = plans(domain, library_problem(n, carts))
    executor = cases.build(
        world,
        table,
        skills=skills(needs),
        mode=mode,
        anchoring_config=AnchoringConfig(retries=3),
    )
    outcome = executor.execute(plan)
    assert outcome.success, outcome.reason
    return world, executor


TABLE_I = {
    "none": lambda n: 8 * n,
    "absolute": lambda n: 6 + 4 * (n - 1),
    "relative": lambda n: 4 + 2 * (n - 1),
}


@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_table_i_counts_follow_the_number_of_books(mode, n, plans, domain) -> None:
    world, _ = run(mode, n, plans, domain)
    assert sum(world.counters.camera.values()) == TABLE_I[mode](n)
    # Only the cart and the holder are head-camera objects.
    assert set(world.counters.camera) <= {"cart", "holder"}


def test_relative_mode_re_anchors_the_obstacle_through_the_relation(
    plans, domain
) -> None:
    _, executor = run("relative", 3, plans, domain)
    # Per book after the first: 2.2 (cart) and 5.2 (holder), and Task 1's holder.
    assert executor.resolver.counts["relative"] >= 2 * 2


NO_TASK3_LOOK = {**NEEDS, "open-book": Needs()}
NO_OBSTACLES = {
    **NEEDS,
    "place-on-holder": Needs(targets=("holder",)),
    "put-on-cart": Needs(targets=("cart",)),
}


@pytest.mark.parametrize(
    ("needs", "expected"),
    [
        (
            NO_TASK3_LOOK,
            {"none": 7, "absolute": (6, 4), "relative": (4, 2)},
        ),
        (
            # Without the obstacles of Tasks 2 and 5 the holder is next needed in
            # Task 1, after the move to the cart: absolute acquires it there again.
            NO_OBSTACLES,
            {"none": 6, "absolute": (4, 3), "relative": (4, 2)},
        ),
    ],
    ids=["task-3-without-look", "tasks-2-5-without-obstacles"],
)
@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
def test_counts_follow_the_task_list(needs, expected, mode, plans, domain) -> None:
    for n in (1, 3):
        world, _ = run(mode, n, plans, domain, needs=needs)
        if mode == "none":
            want = expected["none"] * n
        else:
            first, further = expected[mode]
            want = first + further * (n - 1)
        assert sum(world.counters.camera.values()) == want, n


@pytest.mark.parametrize(
    ("mode", "extra"),
    # After the replacement the cart is acquired again; relative also acquires the
    # holder, whose relation to the old cart was deleted, and relates the two anew.
    [("none", 0), ("absolute", 1), ("relative", 2)],
)
def test_a_replaced_cart_is_acquired_again(mode, extra, plans, domain) -> None:
    world, executor = run(mode, 2, plans, domain, carts=2)
    # Four books in all; the new cart's first book is no "first book" of Table I.
    assert sum(world.counters.camera.values()) == TABLE_I[mode](4) + extra
    replaced = [
        r for r in executor.trace.of_kind("event") if r["event"] == "object_replaced"
    ]
    assert len(replaced) == 1 and replaced[0]["obsolete"] == ["cart"]
    if mode == "relative":
        assert executor.resolver.relative.net.relation("cart", "holder") is not None


@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
def test_failed_acquisitions_are_counted_and_repeated(mode, plans, domain) -> None:
    base = TABLE_I[mode](3)
    failing = {0, 3, base // 2}
    world, executor = run(
        mode, 3, plans, domain, world=double(fail_acquisitions=failing)
    )
    failed = [r for r in executor.trace.of_kind("acquisition") if r.get("failed")]
    assert len(failed) == sum(world.counters.failed.values()) == len(failing)
    assert sum(world.counters.camera.values()) == base + len(failing)


def test_the_library_needs_name_objects_of_the_domain() -> None:
    assert set(NEEDS) == {
        "take-from-cart",
        "user-moves-robot",
        "place-on-holder",
        "open-book",
        "catalog-book",
        "close-book",
        "take-from-holder",
        "put-on-cart",
        "replace-cart",
    }
    for needs in NEEDS.values():
        assert set(needs.targets) | set(needs.obstacles) <= {"cart", "holder"}
    assert book_names(1, 2) == ("book1", "book2")
    assert not math.isnan(STATIONS["holder"].yaw)


@pytest.mark.parametrize(
    "bad", [{"spacing": -0.1}, {"settle": 0.0}, {"move_sd": (0.03, math.inf)}]
)
def test_library_config_is_checked(bad) -> None:
    from executor.scenarios.library.skills import LibraryConfig

    with pytest.raises(ValueError, match="finite and > 0"):
        LibraryConfig(**bad)
    with pytest.raises(ValueError, match="close_looks"):
        LibraryConfig(close_looks=0)


def test_task_5_needs_the_cart_s_accuracy_by_the_row_s_state() -> None:
    """The first book from the cart anchor; the next by the end book's shelf margin."""
    import numpy as np

    from executor.scenarios.library.shelves import CartLayout
    from executor.scenarios.library.skills import LibraryConfig

    config = LibraryConfig()
    library = LibrarySkills(config)
    put = library.registry()["put-on-cart"]
    args = ("book1", "load1")
    assert (
        put.tolerance_of(args)["cart"]
        == NEEDS["put-on-cart"].tolerance_of(args)["cart"]
    )
    library.state.layout = CartLayout(np.zeros(2), np.array([1.0, 0.0]), 0.05, 20, 0.9)
    eps = []
    for done in (1, 2, 10, 20):
        library.state.on_second_shelf = done
        eps.append(put.tolerance_of(args)["cart"])
    # The row's ends stand 0.3325 m from the middle: 0.40 - 0.3325 - 0.016.
    assert eps[0] == pytest.approx(0.0515) == eps[3]
    assert eps[0] < eps[1] < eps[2] == config.hand_view
    assert put.tolerance_of(args)["holder"] == config.clearance
