"""The library's furniture keeps its place in Reacquire's prediction.

The cart, the holder and the table are not moved while the robot works, so a
detection after the user moved the robot is weighed against where the object
was: a detection cut by the image border (decimetres of reported deviation)
then moves the anchor little, a sharp one moves it to itself.
"""

import numpy as np

import anchoring
from anchoring.find import ground
from anchoring.matching import MatchResult
from executor.resolution.priors import MOVED_STD, after_move
from executor.scenarios.library.skills import ANCHORING


def _anchor() -> anchoring.Anchor:
    percept = anchoring.Percept(
        "camera:1",
        "camera",
        0.0,
        {"position": np.array([0.6, -0.8, 0.78])},
        {"position": np.eye(3) * 0.02**2},
    )
    description = anchoring.SymbolicDescription(frozenset({"blue"}))
    result = MatchResult(1.0, 1.0, {}, frozenset())
    assert ANCHORING.find is not None
    return ground("cart", description, percept, result, ANCHORING.find)


def test_a_minute_unseen_leaves_the_furniture_where_the_robot_move_puts_it() -> None:
    assert ANCHORING.reacquire is not None
    accel = ANCHORING.reacquire.effective_track().cycle.accel_std
    mean, cov = after_move(None, accel)(_anchor(), 60.0)
    assert np.allclose(mean, [0.6, -0.8, 0.78])
    assert np.sqrt(np.linalg.eigvalsh(cov).max()) < 1.2 * MOVED_STD
