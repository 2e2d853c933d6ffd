"""Where the resolver looks for a symbol's object: spatial priors and gates.

Find takes a symbol's expected position as a prior (:data:`PRIOR_STD`), mode
``none`` re-detects near where the symbol was anchored (:func:`near_prior`), and
Reacquire after a robot move widens the prediction to at least :data:`MOVED_STD`
(:func:`after_move`). Pure functions of anchors, percepts and parameters.
"""

from __future__ import annotations

import math

import numpy as np

import anchoring
from anchoring.cycle import predict_states

#: Per-axis standard deviation (m) of an expected position: the world model's prior
#: error (0.15 m in the suitcase world) and the offset between an object's centre and
#: the centroid of its visible surface, which the camera measures (~0.1 m).
PRIOR_STD = 0.2

#: Per-axis standard deviation (m) added to a believed position once the robot has
#: moved since the object was seen: odometry drift over a move of a few metres
#: (2 cm/m, about 1 degree of heading at 1-3 m range) and the change of viewpoint
#: (from 3 m away the camera sees the front face, from 1 m also the top: the
#: measured centroid moves by up to ~0.15 m).
MOVED_STD = 0.1

#: Probability that a position gate keeps the right object.
GATE_PROBABILITY = 0.99


def after_move(
    hook: anchoring.SymbolicPrediction | None, accel_std: float
) -> anchoring.SymbolicPrediction:
    """Return Reacquire's prediction after a robot move.

    The hook's prediction if it makes one, else the constant-velocity one
    (``accel_std`` as Reacquire's), its position covariance at least
    :data:`MOVED_STD` along every axis (:func:`floored`). Measured in the
    suitcase world (20 seeds): after ``gonear`` the same case is seen up to 0.21 m
    from its anchor (0.13 m of it in height), where the anchor's and the
    detection's covariances (~3 cm each) gated it out; a look-alike is at least
    0.7 m away, outside the widened gate (~0.4 m).
    """

    def predict(
        anchor: anchoring.Anchor, elapsed: float
    ) -> tuple[np.ndarray, np.ndarray] | None:
        guess = None if hook is None else hook(anchor, elapsed)
        if guess is None:
            if anchor.state is None:
                return None
            x, P = predict_states(
                anchor.state.x[None], anchor.state.P[None], elapsed, accel_std
            )
            d = anchor.state.dim
            guess = (x[0, :d], P[0, :d, :d])
        return np.asarray(guess[0], dtype=float), floored(guess[1])

    return predict


def near_prior(anchor: anchoring.Anchor) -> anchoring.SpatialPrior | None:
    """Return the planar prior "where the anchor places its object", or None.

    Its covariance is the anchor's, at least :data:`MOVED_STD` along every axis
    (the robot may have moved since); only (x, y) are compared, since the height of a region's
    centroid changes with the viewpoint.
    """
    if anchor.position is None or anchor.state is None:
        return None
    cov = floored(anchor.state.P[:2, :2])
    return anchoring.SpatialPrior(anchor.position[:2], cov, GATE_PROBABILITY)


def expected_prior(expected: tuple[float, float]) -> anchoring.SpatialPrior:
    """Return the prior of a symbol's expected position (world model, :data:`PRIOR_STD`)."""
    return anchoring.SpatialPrior(
        np.asarray(expected, dtype=float)[:2],
        np.eye(2) * PRIOR_STD**2,
        GATE_PROBABILITY,
    )


def floored(cov: np.ndarray, std: float = MOVED_STD) -> np.ndarray:
    """Return ``cov`` with every variance along its principal axes at least std².

    A floor, not a sum: reacquiring again and again at one time does not widen
    the prediction further (a failed Reacquire keeps the prediction).

    >>> floored(np.diag([0.001, 0.04]), 0.1).round(3).tolist()
    [[0.01, 0.0], [0.0, 0.04]]
    """
    w, V = np.linalg.eigh(np.asarray(cov, dtype=float))
    return (V * np.maximum(w, std**2)) @ V.T  # V max(Λ, σ²) Vᵀ


def distance2(
    prior: anchoring.SpatialPrior,
    percept: anchoring.Percept,
    params: anchoring.FindParams,
) -> float:
    """Return the percept's d² to the prior (infinite without a position)."""
    position = percept.position(params.position)
    if position is None:
        return math.inf
    return prior.distance2(position, position_covariance(percept, params))


def position_covariance(
    percept: anchoring.Percept, params: anchoring.FindParams
) -> np.ndarray:
    """Return the percept's position covariance (Find's default if it has none)."""
    position = percept.position(params.position)
    size = 3 if position is None else position.size
    cov = percept.covariances.get(params.position)
    if cov is None:
        return np.eye(size) * params.default_position_std**2
    return np.asarray(cov)
