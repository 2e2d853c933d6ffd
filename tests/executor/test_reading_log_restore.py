"""The reading log: a candidate's readings put back, and more readings compared."""

from __future__ import annotations

from executor.verification.comparison import ReadingLog, compare


def test_restore_puts_back_every_record_of_the_atom_and_no_other() -> None:
    log = ReadingLog(
        degrees={"coffee a": [0.9, 0.8], "coffee b": [0.1]},
        nothing={"coffee a": 1},
        places={"coffee a": (1.0, 0.0)},
        at={"coffee a": (1.0, 0.1)},
        times={"coffee a": 2.0},
    )
    kept = log.kept("coffee a")
    log.degrees["coffee a"].append(0.05)
    log.unknown["coffee a"] = 2
    log.at["coffee a"] = (0.0, 0.5)
    log.degrees["coffee b"].append(0.2)
    log.restore("coffee a", kept)
    assert log.degrees == {"coffee a": [0.9, 0.8], "coffee b": [0.1, 0.2]}
    assert log.nothing == {"coffee a": 1} and log.unknown == {}
    assert log.at["coffee a"] == (1.0, 0.1) and log.times["coffee a"] == 2.0


def test_more_readings_of_two_odours_decide_what_three_each_do_not() -> None:
    # Three readings each sit inside the margin; nine each beat it.
    few = {"a": [0.9, 0.5, 0.6], "b": [0.2, 0.5, 0.4]}
    assert compare(few, 4.24).chosen is None
    many = {"a": [0.999] * 6 + few["a"], "b": [0.01] * 6 + few["b"]}
    assert compare(many, 4.24).chosen == "a"
