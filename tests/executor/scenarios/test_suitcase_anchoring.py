"""A suitcase keeps its place in Reacquire's prediction, however long it was out of view.

The cases stand still while the robot works (a person's unseen changes are the
executor's to notice, not the motion model's), so an anchor reacquired after a
long search for another case keeps its own place and a gate that holds only
what stands there, not every case in the room.
"""

import numpy as np

import anchoring
from anchoring.find import ground
from anchoring.matching import MatchResult
from executor.resolution.priors import MOVED_STD, after_move
from executor.scenarios import scenario
from executor.scenarios.suitcase.motion import ANCHORING


def _anchor() -> anchoring.Anchor:
    percept = anchoring.Percept(
        "camera:1",
        "camera",
        0.0,
        {"position": np.array([2.7, 1.1, 0.2])},
        {"position": np.eye(3) * 0.03**2},
    )
    description = anchoring.SymbolicDescription(frozenset({"black", "small"}))
    result = MatchResult(1.0, 1.0, {}, frozenset())
    return ground("b", description, percept, result, anchoring.FindParams())


def test_a_case_unseen_for_a_search_stays_where_the_robot_move_puts_it() -> None:
    assert ANCHORING.reacquire is None  # the default gate and tolerances
    predict = after_move(ANCHORING.prediction, 0.5)
    mean, cov = predict(_anchor(), 20.0)
    assert np.allclose(mean, [2.7, 1.1, 0.2])
    assert np.sqrt(np.linalg.eigvalsh(cov).max()) < 1.2 * MOVED_STD


def test_the_suitcase_scenario_anchors_with_cases_that_stand_still() -> None:
    spec = scenario("suitcase")
    assert spec.anchoring == "executor.scenarios.suitcase.motion:ANCHORING"
