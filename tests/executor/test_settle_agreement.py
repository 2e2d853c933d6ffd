"""The last approach is corrected only by sightings that agree with their covariances.

Under heavy noise a look-alike beside the target can take the target's place in
one of the fresh images of the final check; the average of the sightings is then
a place between two cases, and driving there leaves the robot before neither.
The seed is a development seed (11400-11599), never a reported one.
"""

from __future__ import annotations

import numpy as np

from executor.experiments.robustness.conditions import Condition
from executor.experiments.robustness.sweep import Task, run_task
from executor.scenarios import scenario
from executor.verification.settle import scatter

PIXELS = (("detector", "pixels"),)


def test_scatter_is_chi2_of_points_about_their_weighted_mean() -> None:
    covs = np.stack([np.eye(2) * 0.01, np.eye(2) * 0.04])
    points = np.array([[0.0, 0.0], [0.5, 0.0]])
    # the mean lies at 0.1 (weights 100 and 25): 100·0.1² + 25·0.4² = 5
    assert np.isclose(scatter(points, covs), 5.0)
    assert scatter(np.array([[1.0, 2.0]] * 3), np.stack([np.eye(2)] * 3)) == 0.0


def test_sightings_of_two_cases_do_not_move_the_robot_off_the_target() -> None:
    # noise x4: two of the three fresh images gave the anchor of b the percept
    # of c beside it; their mean was 0.3 m off b and the re-approach turned
    # the robot 24 degrees away from it, toward no case
    row = run_task(
        Task(scenario("suitcase"), 11502, Condition(noise_scale=4.0), PIXELS)
    )
    assert row["outcome"] in ("true_success", "honest_failure"), row
    assert row["truth_detail"] == "label on b, robot before b", row
