"""Track after coasting: a hit on an anchor predicted for a while is confirmed first.

While an anchor is predicted only (no acceptable percept), its gate grows with its
covariance, and so does the chance that a detector's false positive falls in it
with no rival beside it (traffic, noise x3 with false positives, seed 28: after five
predicted frames a lone spurious percept lies in the gate, 3 m from the car). A percept
taken then is in effect a reacquisition, so it is treated as one: with
``TrackParams.reconfirm_after`` set, a Track hit on an anchor that has gone unseen
that long starts a :class:`~anchoring.initiation.Tentative` instead of grounding
the anchor, and only a tentative confirmed by the M-of-N rule (the same rule as
Reacquire's, :class:`~anchoring.initiation.Confirmation`) grounds it. A hit on an
anchor seen recently is taken at once, as without the rule.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import replace

from anchoring.anchor import Anchor, AnchorStatus
from anchoring.initiation import Confirmation, Tentative, confirm_pending
from anchoring.percept import Percept
from anchoring.predicates import Grounding
from anchoring.track import Constraint, TrackOutcome, TrackParams, track_many


def coasting(anchor: Anchor, dt: float, params: TrackParams) -> bool:
    """Return whether a hit on ``anchor`` ``dt`` s on must be confirmed first.

    >>> from anchoring.description import SymbolicDescription
    >>> a = Anchor("car", SymbolicDescription(frozenset({"car"})), None, {}, None,
    ...            time=1.0, time_grounded=0.5, status=AnchorStatus.PREDICTED)
    >>> coasting(a, 0.1, TrackParams(reconfirm_after=0.5))
    True
    >>> coasting(a, 0.1, TrackParams()), coasting(a, 0.1, TrackParams(reconfirm_after=1))
    (False, False)
    """
    limit = params.reconfirm_after
    return (
        limit is not None
        and anchor.status is AnchorStatus.PREDICTED
        and anchor.unseen_for + dt >= limit
    )


def track_confirmed(
    anchors: Sequence[Anchor],
    tentatives: Mapping[str, Sequence[Tentative]],
    percepts: Sequence[Percept],
    dt: float,
    grounding: Grounding,
    params: TrackParams,
    rule: Confirmation,
    constraints: Sequence[Constraint] = (),
    eligible: Collection[str] | None = None,
) -> tuple[list[TrackOutcome], dict[str, tuple[Tentative, ...]]]:
    """Track ``anchors`` one frame, a hit after coasting confirmed M of N first.

    First the tentatives of coasting anchors are followed one frame
    (:func:`anchoring.initiation.advance`); an anchor with a confirmed one is
    grounded on it (status TRACKED). Then every other anchor is tracked together
    on the percepts left (:func:`anchoring.track.track_many`, exactly as without
    this rule when no anchor coasts). A coasting anchor's hit starts a new
    tentative (while fewer than ``rule.max_tentatives`` are kept) and the anchor
    itself is updated by prediction only, keeping the vetoes of the frame.

    Args:
        anchors: The anchors to track (of distinct symbols).
        tentatives: Symbol -> its tentatives so far, oldest first.
        percepts: The percepts of this frame.
        dt: Seconds since the anchors' time, >= 0.
        grounding: The predicate grounding relation g.
        params: Track's configuration; its ``reconfirm_after`` says when an
            anchor coasts (:func:`coasting`).
        rule: The M-of-N rule a coasting anchor's hit is confirmed by.
        constraints: Symbolic constraints that may veto a percept.
        eligible: The symbols the rule applies to (None: all). The manager
            passes those whose coasting follows a Track hit: right after Find or
            a reacquisition the motion is not yet estimated and the rule would
            hold the anchor in prediction while its gate is widest.

    Returns:
        One outcome per anchor (in input order), and the tentatives of every
        coasting anchor after this frame (none for one grounded now).
    """
    pending = [
        i
        for i, anchor in enumerate(anchors)
        if not rule.immediate
        and coasting(anchor, dt, params)
        and (eligible is None or anchor.symbol in eligible)
    ]
    confirmed, kept, taken = confirm_pending(
        [anchors[i] for i in pending],
        tentatives,
        percepts,
        dt,
        grounding,
        params,
        rule,
        AnchorStatus.TRACKED,
        constraints,
    )
    outcomes = {pending[j]: outcome for j, outcome in confirmed.items()}
    rest = [i for i in range(len(anchors)) if i not in outcomes]
    free = [p for p in percepts if p.id not in taken]
    tracked = track_many(
        [anchors[i] for i in rest], free, dt, grounding, params, constraints
    )
    for i, outcome in zip(rest, tracked, strict=True):
        anchor = anchors[i]
        if anchor.symbol not in kept or outcome.percept_id is None:
            outcomes[i] = outcome
            continue
        waiting = kept[anchor.symbol]
        if len(waiting) < rule.max_tentatives:
            kept[anchor.symbol] = (*waiting, Tentative(outcome.anchor))
        predicted = track_many([anchor], (), dt, grounding, params)[0]
        outcomes[i] = replace(predicted, vetoes=outcome.vetoes)
    return [outcomes[i] for i in range(len(anchors))], kept
