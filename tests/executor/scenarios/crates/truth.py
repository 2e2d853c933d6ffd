"""The crates run's truth: the robot truly ends near the crate with the label."""

from __future__ import annotations

import math
from typing import Any

from executor.experiments.robustness.truth import Verdict, false_claims, sensed_atoms
from tests.executor.scenarios.crates.world import PLACES, marked_crate

#: How near (m) the robot must stand to a crate: its stand-off and a margin.
NEAR = 1.3


def truth(world: Any, trace: Any, report: Any) -> Verdict:
    """Return whether the robot stands near the marked crate, and its label claims."""
    del trace  # the crates are the problem's symbols: no anchor to follow
    marked = marked_crate(world)
    pose = world.true_pose()
    near = [
        name
        for name in PLACES
        if math.hypot(
            pose.x - world.true_position(name)[0], pose.y - world.true_position(name)[1]
        )
        < NEAR
    ]
    claims = [
        (f"marked {args[0]}", belief, args[0] == marked, f"label on {marked or 'none'}")
        for predicate, args, belief in sensed_atoms(report)
        if predicate == "marked" and len(args) == 1
    ]
    return Verdict(
        marked is not None and marked in near,
        f"label on {marked or 'no crate'}, robot near {', '.join(near) or 'no crate'}",
        false_claims=false_claims(claims),
    )
