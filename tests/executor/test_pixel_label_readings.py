"""End to end with the pixel detector: no label read where its absence does not show.

A reader of pixels reads the face it sees. From behind a case it sees the back,
as wide as the front and as bare; at a steep angle the label's pixels thin out
and a colour edge can cut the label off the face's region. Neither reading is
the label's absence: the runs read again from the side the label is on, and
report nothing sensed that the truth denies (a success is a true one, a failure
an honest one). The
seeds are development seeds (11400-11599), never the reported ones.
"""

from __future__ import annotations

import pytest

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import Task, run_task
from executor.scenarios import scenario

PIXELS = (("detector", "pixels"),)


@pytest.mark.parametrize(
    ("seed", "knobs"),
    [
        # b and c swapped while a person stood before the camera: the robot
        # read c from behind its back (133° from the front) and said "no label".
        (11411, {"disturb": "swap", "disturb_rate": 1.0}),
        # noise x4: the labelled front of c read at 48° off, the label cut off
        # the face's region by its colour edge, and said "no label".
        (11443, {"noise_scale": 4.0}),
    ],
)
def test_a_back_or_grazing_reading_is_not_sensed_false(seed: int, knobs: dict) -> None:
    row = run_task(Task(scenario("suitcase"), seed, Condition(**knobs), PIXELS))
    assert row["false_claims"] == [], row
    assert row["outcome"] in ("true_success", "honest_failure"), row
