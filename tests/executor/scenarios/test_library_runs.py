"""The library end to end in pybullet: Tasks 1-5 per book, Table I's counts emerge."""

import pytest

import worlds
from executor.cli import main
from executor.runner import PlanCache, run_in_world
from executor.scenarios import scenario
from executor.trace import Trace

TABLE_I = {
    "none": lambda n: 8 * n,
    "absolute": lambda n: 6 + 4 * (n - 1),
    "relative": lambda n: 4 + 2 * (n - 1),
}


@pytest.fixture(scope="module")
def plans() -> PlanCache:
    return PlanCache()


def catalogue(mode, plans, *, seed=0, **params):
    trace = Trace()
    with worlds.make_world("library", seed=seed, **params) as world:
        report = run_in_world(
            scenario("library"), world, seed, mode, trace=trace, plans=plans
        )
        states = world.book_states()
        counters = world.counters
    assert report.success, report.reason
    assert report.replans == 0  # no grasp or placement failed
    assert len(states) == params["n"] * params.get("carts", 1)
    assert all(s.catalogued and s.on_second_shelf for s in states.values()), states
    assert report.mv_operations == sum(counters.camera.values())
    assert report.hand_camera == sum(counters.hand_camera.values()) > 0
    return report, trace, counters


@pytest.mark.parametrize("mode", ["none", "absolute", "relative"])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_every_book_is_catalogued_with_table_i_counts(n, mode, plans) -> None:
    report, _, counters = catalogue(mode, plans, n=n)
    assert report.mv_operations == TABLE_I[mode](n)
    assert set(counters.camera) == {"cart", "holder"}  # books: hand camera only
    assert len(report.extra["holder_variance"]) == n


def test_the_holder_grows_more_accurate_through_the_refined_relation(plans) -> None:
    # The refinement's arithmetic on the oracle's detections (covariance: the
    # injected noise's); Table I's tests run the library on the default detector.
    report, trace, _ = catalogue("relative", plans, n=3, detector="oracle")
    variances = report.extra["holder_variance"]
    for axis in (0, 1):
        assert variances[0][axis] > variances[1][axis] > variances[2][axis]
    accuracy = report.extra["holder_accuracy"]
    assert accuracy[0] < accuracy[1] < accuracy[2]
    # Book 1's cart detection made the relation; books 2 and 3 refine it.
    assert report.extra["refinements"] == 2
    assert [r["source"] for r in trace.of_kind("holder_variance")] == ["relation"] * 3
    assert all(r["accepted"] for r in trace.of_kind("refine"))


def test_without_relations_the_holder_is_detected_for_every_book(plans) -> None:
    report, trace, _ = catalogue("none", plans, n=2)
    assert report.extra["refinements"] == 0 and not trace.of_kind("refine")
    assert [r["source"] for r in trace.of_kind("holder_variance")] == ["detected"] * 2


@pytest.mark.parametrize(("mode", "extra"), [("absolute", 1), ("relative", 2)])
def test_a_new_cart_is_acquired_again_and_related_anew(mode, extra, plans) -> None:
    report, trace, _ = catalogue(mode, plans, n=1, carts=2)
    assert report.mv_operations == TABLE_I[mode](2) + extra
    replaced = [r for r in trace.of_kind("event") if r["event"] == "object_replaced"]
    assert [r["obsolete"] for r in replaced] == [["cart"]]


@pytest.mark.parametrize("mode", ["none", "relative"])
def test_failed_detections_add_to_the_count_and_replay_by_seed(mode, plans) -> None:
    runs = [
        catalogue(
            mode,
            plans,
            n=2,
            seed=4,
            camera=worlds.CameraConfig(failure_probability=0.3),
        )
        for _ in range(2)
    ]
    (report, trace, counters), (again, _, _) = runs
    failed = [r for r in trace.of_kind("acquisition") if r.get("failed")]
    assert len(failed) == sum(counters.failed.values()) == report.failed_acquisitions
    assert failed  # the seed makes some fail
    assert report.mv_operations == TABLE_I[mode](2) + len(failed)
    assert again.to_json() == report.to_json()


@pytest.mark.slow
@pytest.mark.parametrize(
    ("mode", "total"), [("none", 160), ("absolute", 82), ("relative", 42)]
)
def test_twenty_books_give_table_i_totals(mode, total, plans) -> None:
    report, _, _ = catalogue(mode, plans, n=20)
    assert report.mv_operations == total


def test_cli_account_ends_with_the_mv_count(capsys) -> None:
    assert main(["run", "library", "--books", "1", "--mode", "relative"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out[-1] == "MV operations (head camera): 4"
    assert any("holder for book1 (relation)" in line for line in out)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "suitcase", "--books", "2"], "takes no --books"),
        (["run", "library", "--books", "0"], "argument --books: must be in 1..20"),
        (["run", "library", "--carts", "0"], "argument --carts: must be in 1..10"),
        (["run", "library", "--detection-failure", "1.5"], "detection_failure"),
    ],
)
def test_cli_rejects_bad_library_options(argv, message, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_accuracy_mode_catalogues_every_book_with_fewer_acquisitions(plans) -> None:
    """The cart and holder once at the start, and again for one book only.

    That is the first book put on the second shelf: it is placed from the cart
    anchor, which must hold the shelf's 5 cm margin, and the holder is its
    obstacle (the pixel detector's calibrated covariances leave neither
    predicted accurately enough after the user's moves). The next ones go
    beside the row's end book, for which the cart and the holder predicted
    through the relation suffice.
    """
    report, trace, counters = catalogue("accuracy", plans, n=3)
    assert report.mv_operations == 2 + 2 < TABLE_I["relative"](3)
    assert not trace.of_kind("recovery")
    assert report.anchoring["predicted"] > 0 and report.anchoring["hand"] > 0


def test_accuracy_mode_counts_failed_detections_and_stays_correct(plans) -> None:
    report, trace, counters = catalogue(
        "accuracy",
        plans,
        n=2,
        seed=4,
        camera=worlds.CameraConfig(failure_probability=0.3),
    )
    failed = [r for r in trace.of_kind("acquisition") if r.get("failed")]
    assert len(failed) == sum(counters.failed.values()) == report.failed_acquisitions
    # 2 books: the cart and the holder at the start and at the first Task 5.
    assert report.mv_operations == 4 + len(failed)


@pytest.mark.slow
def test_twenty_books_in_accuracy_mode_stay_within_the_target(plans) -> None:
    report, trace, _ = catalogue("accuracy", plans, n=20)
    assert report.mv_operations <= 12  # 11 with the pixel detector, 8 the oracle
    assert not [r for r in trace.of_kind("skill") if not r["success"]]


def test_a_book_taken_from_the_second_shelf_unseen_fails_the_run(plans) -> None:
    """The last book's overviews of the row show one book fewer than were put there."""
    with worlds.make_world("library", seed=0, n=3) as world:
        done: list[str] = []

        def on_record(record: dict) -> None:
            # While the robot takes the last book, a person takes the first one
            # back off the second shelf (the head camera never sees books).
            if record["kind"] == "step" and record["action"].startswith(
                "take-from-cart book3"
            ):
                shelved = [
                    n for n, s in world.book_states().items() if s.on_second_shelf
                ]
                world.apply(worlds.UserRemoveObject(shelved[0]))
                done.append(shelved[0])

        trace = Trace(on_record=on_record)
        report = run_in_world(
            scenario("library"),
            world,
            0,
            "absolute",
            trace=trace,
            plans=plans,
        )
    assert done and not report.success
    first = next(r for r in trace.records if r["kind"] == "skill" and not r["success"])
    assert "overviews of the second shelf show 2 of the 3 books" in first["message"]
