"""How the suitcase run anchors its cases: objects that stand still.

Nobody moves a case while the robot works, except a person the robot does not
see, and what the robot's own images showed tells it when that may have
happened (:mod:`executor.resolution.unseen`): the motion model need not. The
default constant-velocity model of Reacquire (an initial velocity σ of 1 m/s,
accelerations of 0.5 m/s²) lets a case's predicted place spread with the time
it was out of view (some 600 m² after 17 s of looking for another case), until
its gate holds every case in view and the anchor takes whichever scores best.
Reacquire's prediction is the symbolic one of seed 001 (Section 3.3: part of the
prediction is done by the symbol system) instead: a case is where its anchor
last placed it, as uncertain as it was then, widened after a robot move by the
resolver's odometry floor (:data:`executor.resolution.priors.MOVED_STD`),
however long it was unseen. Track, over the short steps between the images of
one look, keeps the default model.
"""

from __future__ import annotations

import numpy as np

import anchoring
from executor.configuration import AnchoringConfig


def stands_still(
    anchor: anchoring.Anchor, elapsed: float
) -> tuple[np.ndarray, np.ndarray] | None:
    """Return where a case reappears: its anchor's place and covariance (any ``elapsed``).

    None (the motion model's prediction) for an anchor without a position.

    >>> from types import SimpleNamespace
    >>> from anchoring.anchor import SpatialState
    >>> state = SpatialState(np.array([2.0, 1.0, 0.2, 0.1, 0.0, 0.0]), np.eye(6) * 0.01)
    >>> mean, cov = stands_still(SimpleNamespace(state=state), 17.0)
    >>> mean.tolist(), float(cov[0, 0])
    ([2.0, 1.0, 0.2], 0.01)
    """
    if anchor.state is None:
        return None
    d = anchor.state.dim
    return anchor.state.x[:d].copy(), anchor.state.P[:d, :d].copy()


#: The suitcase run's anchoring: Reacquire predicts that a case stands still.
ANCHORING = AnchoringConfig(prediction=stands_still)
