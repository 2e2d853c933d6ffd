"""The HTML report: plan tree, labelled frames, anchor timeline, figures, summary."""

import doctest
import importlib
import re

import pytest

from executor.report.frames import Box, FrameStore, boxes, percept_labels
from executor.report.html import build_html
from executor.report.plan_svg import PlanTextError, mark_taken, parse_plan, plan_svg
from executor.report.timeline import timeline_svg
from executor.runner import run_scenario
from executor.scenarios import scenario
from executor.trace import Trace

SUITCASE_PLAN = (
    "((gonear b) (observe b) (if ((white-label b . true)) (:success)) "
    "(if ((white-label b . false)) ((gonear c) (:success))))"
)


@pytest.fixture(scope="module")
def suitcase_run():
    store, trace = FrameStore(), Trace()
    report = run_scenario(
        scenario("suitcase"), 0, "absolute", trace=trace, frame_sink=store
    )
    return report, trace.records, store.frames


def test_parse_plan_reads_the_lisp_form_back() -> None:
    root = parse_plan(SUITCASE_PLAN)
    assert (root.kind, root.text) == ("action", "gonear b")
    sense = root.children[0][1]
    assert sense.kind == "sense" and [e for e, _ in sense.children] == [
        "white-label b = true",
        "white-label b = false",
    ]
    with pytest.raises(PlanTextError):
        parse_plan("(a) (b)")


def test_mark_taken_follows_the_observed_branch_and_marks_outcomes() -> None:
    root = parse_plan(SUITCASE_PLAN)
    records = [
        {"kind": "step", "action": "gonear b"},
        {"kind": "skill", "action": "gonear b", "success": True, "message": ""},
        {"kind": "step", "action": "observe b"},
        {"kind": "skill", "action": "observe b", "success": True, "message": ""},
        {"kind": "branch", "action": "observe b", "observed": {"white-label b": False}},
        {"kind": "step", "action": "gonear c"},
        {"kind": "skill", "action": "gonear c", "success": False, "message": "blocked"},
        {"kind": "outcome", "success": False, "reason": "gonear c failed"},
    ]
    mark_taken([root], records)
    sense = root.children[0][1]
    true_goal, false_branch = (c for _, c in sense.children)
    assert root.outcome == sense.outcome == "ok"
    assert not true_goal.taken and false_branch.taken
    assert false_branch.outcome == "failed" and false_branch.message == "blocked"
    svg = plan_svg(root)
    assert svg.count("taken") == 3 and "✗" in svg


def test_a_sub_plan_takes_its_own_steps_and_the_main_plan_resumes() -> None:
    main = parse_plan("((gonear cup) (grasp cup) (:success))")
    sub = parse_plan("((gonear k0) (:success))")
    records = [
        {"kind": "step", "action": "gonear k0"},
        {"kind": "skill", "action": "gonear k0", "success": True},
        {"kind": "step", "action": "gonear cup"},
        {"kind": "skill", "action": "gonear cup", "success": True},
        {"kind": "outcome", "success": True},
    ]
    mark_taken([main, sub], records)
    assert sub.outcome == main.outcome == "ok"
    assert main.children[0][1].taken is False  # grasp never ran


def test_percept_labels_name_the_anchored_symbol_and_degree() -> None:
    labels = percept_labels(
        [
            {
                "kind": "anchoring",
                "operation": "found",
                "symbol": "b",
                "percept": "camera:7",
                "match": [0.8, 1.0],
            },
            {
                "kind": "anchoring",
                "operation": "obsolete",
                "symbol": "b",
                "percept": "camera:7",
                "match": [0.8, 1.0],
            },
        ]
    )
    assert labels == {"camera:7": ("b", (0.8, 1.0), "")}
    assert Box((0, 0, 3, 3), "camera:9", None, None).label == "unanchored"


def test_boxes_come_from_the_percepts_segmented_regions(suitcase_run) -> None:
    _, records, frames = suitcase_run
    labels = percept_labels(records)
    first = frames[0]
    drawn = boxes(first, labels)
    assert [b.bbox for b in drawn] == [p.bbox for p in first.percepts]
    anchored = {b.symbol for f in frames for b in boxes(f, labels)} - {None}
    assert anchored == {"b", "c"}
    found = [r for r in records if r.get("operation") == "found"]
    assert all(r["percept"].startswith("camera:") for r in found)


def test_timeline_has_a_row_per_symbol_and_names_operations(suitcase_run) -> None:
    _, records, _ = suitcase_run
    svg = timeline_svg(records)
    assert ">b</text>" in svg and ">c</text>" in svg
    assert "Find (" in svg and "Reacquire (" in svg


def test_the_report_is_self_contained(suitcase_run) -> None:
    report, records, frames = suitcase_run
    page = build_html(
        records, frames, report.to_json(), scenario="suitcase", status="ok"
    )
    assert page.startswith("<!DOCTYPE html>")
    assert '<svg class="plan"' in page and page.count('<svg class="frame"') == len(
        frames
    )
    assert "data:image/jpeg;base64," in page and "<script" not in page
    # Nothing is fetched: the only URLs are the SVG namespace.
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", page))
    assert urls <= {"http://www.w3.org/2000/svg", "http://www.w3.org/1999/xlink"}
    for key in ("mv_operations", "replans", "seed", "mode", "versions"):
        assert f"<th>{key}</th>" in page


def test_the_hand_strip_labels_the_percepts_the_skills_used() -> None:
    """The book a grasp aimed at and the holder a placement measured are named."""
    store, trace = FrameStore(), Trace()
    report = run_scenario(
        scenario("library"),
        0,
        "accuracy",
        trace=trace,
        frame_sink=store,
        options={"books": 1},
    )
    assert report.success
    labels = percept_labels(trace.records)
    hand = [f for f in store.frames if f.sensor == "hand_camera"]
    drawn = [box for frame in hand for box in boxes(frame, labels)]
    named = {box.label for box in drawn if box.symbol}
    assert "book1 (hand camera)" in named
    assert "holder 1.00 (hand camera)" in named
    # Only the percepts a skill used are named; the rest of the row stays so.
    assert any(box.symbol is None for box in drawn)
    page = build_html(
        trace.records, store.frames, report.to_json(), scenario="library", status="ok"
    )
    strip = page[page.index('<section id="hand">') :]
    strip = strip[: strip.index("</section>")]
    assert "book1 (hand camera)" in strip and "holder 1.00 (hand camera)" in strip


def test_a_failed_run_shows_where_it_failed() -> None:
    records = [
        {"kind": "plan", "time": 0.0, "purpose": "suitcase", "plan": SUITCASE_PLAN},
        {"kind": "step", "time": 0.0, "action": "gonear b", "anchors": {}},
        {"kind": "outcome", "time": 1.0, "success": False, "reason": "b: not found"},
    ]
    page = build_html(
        records, [], {"scenario": "suitcase"}, scenario="suitcase", status="failed"
    )
    assert 'class="status-failed"' in page and "FAILED: b: not found" in page
    assert "node action taken failed" in page


def test_the_frame_store_keeps_at_most_its_limit() -> None:
    store = FrameStore(limit=1)
    store("a")  # type: ignore[arg-type]
    store("b")  # type: ignore[arg-type]
    assert store.frames == ["a"] and store.dropped == 1
    with pytest.raises(ValueError):
        FrameStore(limit=-1)


@pytest.mark.parametrize(
    "name",
    [
        "executor.progress",
        "executor.report.frames",
        "executor.report.plan_svg",
        "executor.report.recording",
        "executor.report.timeline",
    ],
)
def test_doctests(name) -> None:
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0


def test_every_scenario_figure_entry_point_loads() -> None:
    from executor.report.outputs import scenario_figures
    from executor.scenarios import SCENARIOS

    for spec in SCENARIOS.values():
        figures = scenario_figures(spec)
        assert (figures is None) == (spec.figures is None), spec.name
        assert figures is None or callable(figures)
    assert scenario_figures(scenario("suitcase")) is None  # it draws none


def test_scenario_figures_draw_what_the_trace_holds() -> None:
    from executor.report.outputs import scenario_figures

    records = [
        {
            "kind": "anchoring",
            "time": 0.0,
            "operation": "found",
            "symbol": "cart",
            "position": [0.5, -0.7, 0.7],
        },
        {
            "kind": "anchoring",
            "time": 1.0,
            "operation": "relative",
            "symbol": "holder",
            "position": [1.5, -0.1, 0.7],
            "related": ["cart"],
        },
        {
            "kind": "refine",
            "time": 2.0,
            "reference": "cart",
            "target": "holder",
            "accepted": True,
        },
        {
            "kind": "holder_variance",
            "time": 3.0,
            "book": "book1",
            "variance": [0.001, 0.002],
            "accuracy": 0.1,
            "source": "relation",
        },
        {
            "kind": "acquisition",
            "time": 4.0,
            "sensor": "nose",
            "percepts": 1,
            "reading": {"odour_0": 0.6, "odour_1": 0.2},
        },
        {
            "kind": "anchoring",
            "time": 5.0,
            "operation": "vetoed",
            "symbol": "car1",
            "position": [-3.0, 0.2, 0.0],
        },
    ]
    library = scenario_figures(scenario("library"))(records, [])
    assert [c for c, _ in library] == [
        "library: the relation net",
        "library: the holder's variance per book",
    ]
    assert all(svg.startswith("<svg") for _, svg in library)
    (coffee,) = scenario_figures(scenario("coffee"))(records, [])
    assert "smell" in coffee[0]
    (traffic,) = scenario_figures(scenario("traffic"))(records, [])
    assert "vetoed (1)" in traffic[1]
    assert scenario_figures(scenario("coffee"))([], []) == []
