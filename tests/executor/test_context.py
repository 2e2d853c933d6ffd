import pytest

from executor.context import Event, Occurrence, Verdict, decide


@pytest.mark.parametrize(
    ("occurrence", "mode", "obsolete", "relations"),
    [
        (Occurrence(Event.ROBOT_MOVED), "absolute", ["a", "b"], False),
        (Occurrence(Event.ROBOT_MOVED), "none", ["a", "b"], False),
        (Occurrence(Event.ROBOT_MOVED), "relative", ["a", "b"], False),
        (Occurrence(Event.OBJECT_MANIPULATED, "b"), "relative", ["b"], True),
        (Occurrence(Event.OBJECT_MANIPULATED, "z"), "absolute", [], False),
        (Occurrence(Event.OBJECT_REPLACED, "a"), "relative", ["a"], True),
        (Occurrence(Event.OBJECT_REPLACED, "a"), "absolute", ["a"], True),
        (Occurrence(Event.ACQUISITION_FAILED, "a"), "relative", ["a"], False),
        (Occurrence(Event.ACQUISITION_SUCCEEDED, "a"), "absolute", [], False),
        (Occurrence(Event.TASK_ABORTED), "relative", ["a", "b"], True),
        (Occurrence(Event.TASK_STARTED), "absolute", [], False),
        (Occurrence(Event.TASK_FINISHED), "absolute", [], False),
    ],
)
def test_context_rules(occurrence, mode, obsolete, relations) -> None:
    decisions = decide(occurrence, mode, ["a", "b"])
    assert [d.symbol for d in decisions] == obsolete
    assert all(d.verdict is Verdict.OBSOLETE for d in decisions)
    assert all(d.relations is relations for d in decisions)
    assert all(d.reason for d in decisions)


def test_unknown_mode_is_named() -> None:
    with pytest.raises(ValueError, match="unknown mode 'fuzzy'"):
        decide(Occurrence(Event.ROBOT_MOVED), "fuzzy", [])


@pytest.mark.parametrize(
    ("event", "symbol", "message"),
    [
        (Event.OBJECT_MANIPULATED, None, "needs the symbol"),
        (Event.ROBOT_MOVED, "a", "concerns no single symbol"),
    ],
)
def test_occurrence_checks_fire(event, symbol, message) -> None:
    with pytest.raises(ValueError, match=message):
        Occurrence(event, symbol)


def test_a_replacement_names_the_object() -> None:
    with pytest.raises(ValueError, match="object_replaced needs the symbol"):
        Occurrence(Event.OBJECT_REPLACED)
