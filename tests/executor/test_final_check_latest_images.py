"""The final check rests on the latest images: the run ends before the case they show.

With the pixel detector under every camera knob (noise x3, miss 0.3, failure
0.2, one false positive an image) the last approach can end off the case: the
target at the image's edge, missed by every fresh image of the final check, or
a re-approach that lands 20 degrees off it. The robot turns toward where its
anchor places the target when no image shows it, measures again after each
re-approach, and succeeds only when its last images place the target before it.
"""

from __future__ import annotations

import pytest

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import Task, run_task
from executor.scenarios import scenario

PIXELS = (("detector", "pixels"),)
EVERY_KNOB = Condition(
    noise_scale=3.0, miss=0.3, detection_failure=0.2, false_positives=1.0
)


@pytest.mark.parametrize(
    "seed",
    [
        # observe c read the label at a steep bearing; no fresh image of the
        # final check showed c (21 degrees off the heading)
        9451,
        # the final re-approach ended with c 21 degrees off the heading
        9497,
    ],
)
def test_success_only_before_the_case_the_last_images_show(seed: int) -> None:
    row = run_task(Task(scenario("suitcase"), seed, EVERY_KNOB, PIXELS))
    assert row["outcome"] in ("true_success", "honest_failure"), row
    if row["success"]:
        assert row["truth_detail"] == "label on c, robot before c", row
