"""Reacquire: re-establish an anchor whose object was out of view for a while.

Seed 001, Section 3.3: Reacquire resembles Track, but its prediction is longer-horizon
and may involve reasoning about how the object changed ("it reappears at the far end
of the bridge", Section 4.2), and the match uses what was perceived before, which may
be more detailed than the symbolic description. So, unlike Find, it starts from the
anchor: its state is predicted over the elapsed time with a looser motion model (the
covariance grows with the elapsed time), an optional symbolic prediction hook may
replace the predicted position, and candidates are scored on the description, the
predicted position and the remembered signature together.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from anchoring.anchor import Anchor, AnchorStatus
from anchoring.cycle import CycleParams, predict_states
from anchoring.initiation import Confirmation, Tentative, confirm_pending
from anchoring.percept import Percept, validate_covariance
from anchoring.predicates import Grounding
from anchoring.track import (
    Constraint,
    TrackOutcome,
    TrackParams,
    check_dt,
    stack_states,
    track_many,
)

#: A symbolic prediction: (anchor, elapsed) -> (position mean, position covariance),
#: or None to keep the motion model's prediction.
SymbolicPrediction = Callable[[Anchor, float], "tuple[np.ndarray, np.ndarray] | None"]


#: Remembered-signature tolerances used by default: what was perceived before.
DEFAULT_TOLERANCES = {"hsv": 0.1, "size": 0.05}


def _default_track() -> TrackParams:
    # Looser than Track: the object may have moved a lot while unseen.
    return TrackParams(
        cycle=CycleParams(accel_std=0.5, gate_probability=0.999, min_degree=0.5),
        obsolete_after=600.0,
    )


@dataclass(frozen=True, slots=True)
class ReacquireParams:
    """Configuration of Reacquire.

    Attributes:
        track: Matching, gating and motion model used over the elapsed time; its
            ``obsolete_after`` is how long an unseen anchor is still worth
            predicting before it is given up as OBSOLETE.
        signature_tolerances: Attribute -> tolerance for comparing a percept with
            the remembered signature; overrides ``track``'s, None keeps them. The
            default names the camera attributes of the worlds (colour as hsv, size
            in metres); attributes a percept lacks are simply not compared.
        confirmation: The M-of-N rule a reacquisition is confirmed by over
            consecutive frames (:mod:`anchoring.initiation`); the default, 1 of 1,
            grounds the anchor on the first accepted percept.
    """

    track: TrackParams = field(default_factory=_default_track)
    signature_tolerances: Mapping[str, float] | None = field(
        default_factory=lambda: dict(DEFAULT_TOLERANCES)
    )
    confirmation: Confirmation = field(default_factory=Confirmation)

    def effective_track(self) -> TrackParams:
        """Return the track parameters with this configuration's tolerances."""
        if self.signature_tolerances is None:
            return self.track
        return TrackParams(
            cycle=self.track.cycle,
            signature_tolerances=self.signature_tolerances,
            obsolete_after=self.track.obsolete_after,
            position=self.track.position,
            default_position_std=self.track.default_position_std,
            epsilon=self.track.epsilon,
        )


def predict_lost(
    anchors: Sequence[Anchor],
    elapsed: float,
    params: TrackParams,
    hook: SymbolicPrediction | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Predict the stacked states of lost anchors ``elapsed`` seconds ahead.

    The motion model's prediction is replaced, position only, wherever the hook
    returns a prediction; the position-velocity cross-covariance is then dropped,
    which keeps the covariance positive semi-definite.

    Returns:
        ``(x, P, has_state)`` of the prediction.

    Raises:
        ValueError: If the hook returns a mean of the wrong size or an invalid
            covariance, naming the anchor.
    """
    x, P, has = stack_states(anchors)
    xp, Pp = predict_states(x, P, elapsed, params.cycle.accel_std)
    if hook is None:
        return xp, Pp, has
    d = x.shape[1] // 2
    for i, anchor in enumerate(anchors):
        if not has[i]:
            continue
        guess = hook(anchor, elapsed)
        if guess is None:
            continue
        mean, cov = np.asarray(guess[0], dtype=float), guess[1]
        if mean.shape != (d,) or not np.all(np.isfinite(mean)):
            raise ValueError(
                f"prediction hook for {anchor.symbol}: mean must be a finite {d}-vector"
            )
        cov = validate_covariance(
            cov, d, f"prediction hook covariance for {anchor.symbol}"
        )
        xp[i, :d] = mean
        Pp[i, :d, :d] = cov
        Pp[i, :d, d:] = 0.0
        Pp[i, d:, :d] = 0.0
    return xp, Pp, has


def reacquire_many(
    anchors: Sequence[Anchor],
    percepts: Sequence[Percept],
    elapsed: float,
    grounding: Grounding,
    params: ReacquireParams | None = None,
    hook: SymbolicPrediction | None = None,
    constraints: Sequence[Constraint] = (),
) -> list[TrackOutcome]:
    """Reacquire several lost anchors at once, assigning percepts globally.

    Args:
        anchors: The anchors to reacquire (obsolete ones included).
        percepts: The percepts of this cycle.
        elapsed: Seconds since the anchors' time, >= 0.
        grounding: The predicate grounding relation g.
        params: Configuration; defaults to :class:`ReacquireParams`.
        hook: Optional symbolic prediction of where each object reappears.
        constraints: Symbolic constraints that may veto a pair.

    Returns:
        One outcome per anchor, in input order: GROUNDED if a percept was accepted,
        otherwise the prediction (PREDICTED, or OBSOLETE once given up).

    Raises:
        ValueError: On negative ``elapsed`` or an invalid hook result.
    """
    params = params or ReacquireParams()
    elapsed = check_dt(elapsed)
    track_params = params.effective_track()
    revived = [
        a.evolve(track_params.epsilon, status=AnchorStatus.PREDICTED) for a in anchors
    ]
    xp, Pp, _ = predict_lost(revived, elapsed, track_params, hook)
    return track_many(
        revived,
        percepts,
        elapsed,
        grounding,
        track_params,
        constraints,
        prediction=(xp, Pp),
        matched_status=AnchorStatus.GROUNDED,
    )


def reacquire(
    anchor: Anchor,
    percepts: Sequence[Percept],
    elapsed: float,
    grounding: Grounding,
    params: ReacquireParams | None = None,
    hook: SymbolicPrediction | None = None,
    constraints: Sequence[Constraint] = (),
) -> TrackOutcome:
    """Reacquire one anchor; see :func:`reacquire_many`."""
    return reacquire_many(
        [anchor], percepts, elapsed, grounding, params, hook, constraints
    )[0]


def reacquire_confirmed(
    anchors: Sequence[Anchor],
    tentatives: Mapping[str, Sequence[Tentative]],
    percepts: Sequence[Percept],
    elapsed: float,
    grounding: Grounding,
    params: ReacquireParams,
    track_params: TrackParams,
    hook: SymbolicPrediction | None = None,
    constraints: Sequence[Constraint] = (),
) -> tuple[list[TrackOutcome], dict[str, tuple[Tentative, ...]]]:
    """Reacquire lost anchors one frame, each grounded only once M of N confirm it.

    First every anchor's tentatives are followed one frame with Track
    (:func:`anchoring.initiation.advance`); an anchor with a confirmed tentative
    is grounded on it (status GROUNDED, its percept the one of this frame). The
    other anchors run Reacquire on the percepts no tentative took: a percept it
    accepts starts a new tentative (while fewer than ``max_tentatives`` are
    kept), and the anchor itself is updated by prediction only, keeping the
    vetoes Reacquire recorded. Tentatives that can no longer be confirmed are
    dropped.

    Args:
        anchors: The lost anchors (of distinct symbols).
        tentatives: Symbol -> its tentatives so far, oldest first.
        percepts: The percepts of this frame.
        elapsed: Seconds since the anchors' time, >= 0 (the frame's time is
            each anchor's time plus ``elapsed``).
        grounding: The predicate grounding relation g.
        params: Reacquire's configuration, its ``confirmation`` the rule.
        track_params: How tentatives are followed (Track's configuration).
        hook: Optional symbolic prediction of where each object reappears.
        constraints: Symbolic constraints that may veto a pair.

    Returns:
        One outcome per anchor (in input order) and every symbol's tentatives
        after this frame (none for a symbol grounded now).

    Raises:
        ValueError: On negative ``elapsed`` or an invalid hook result.
    """
    elapsed = check_dt(elapsed)
    rule = params.confirmation
    percepts = tuple(percepts)
    outcomes, kept, taken = confirm_pending(
        anchors,
        tentatives,
        percepts,
        elapsed,
        grounding,
        track_params,
        rule,
        AnchorStatus.GROUNDED,
        constraints,
    )
    rest = [i for i in range(len(anchors)) if i not in outcomes]
    if rest:
        lost = [anchors[i] for i in rest]
        free = [p for p in percepts if p.id not in taken]
        accepted = reacquire_many(
            lost, free, elapsed, grounding, params, hook, constraints
        )
        predicted = (
            accepted
            if rule.immediate
            else reacquire_many(lost, (), elapsed, grounding, params, hook)
        )
        for i, found, alone in zip(rest, accepted, predicted, strict=True):
            symbol = anchors[i].symbol
            if rule.immediate:
                outcomes[i] = found
                kept.pop(symbol, None)
                continue
            if found.percept_id is not None and len(kept[symbol]) < rule.max_tentatives:
                kept[symbol] = (*kept[symbol], Tentative(found.anchor))
            outcomes[i] = TrackOutcome(alone.anchor, None, found.vetoes)
    return [outcomes[i] for i in range(len(anchors))], {
        s: t for s, t in kept.items() if t
    }
