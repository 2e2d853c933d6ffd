"""The crates' world: two blue crates in a room, a white label on one of them.

A :class:`worlds.custom.CustomWorld` made by :func:`crates_world`, the record's
world factory. Which crate carries the label is drawn from the seed, or given
(``marked``: the scenario's ``--marked`` option).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from worlds.custom import CustomWorld, box
from worlds.layout import Layout, Placed

HERE = Path(__file__).parent

#: The crates (the world's objects and the problem's symbols) and where they stand.
PLACES = {"left": (2.0, 0.5), "right": (2.0, -0.5)}

#: Which crate may carry the label; ``none`` contradicts the problem's ``oneof``.
MARKED = ("left", "right", "none")

GROUNDING = {
    "crate": {
        "blue": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (200.0, 210.0, 240.0, 250.0),
            "period": 360.0,
        },
        "marked": {"attribute": "label", "membership": "flag", "params": (0.5,)},
    }
}
DESCRIPTIONS = {
    name: {"type": "crate", "predicates": frozenset({"blue"})} for name in PLACES
}


def layout(marked: str) -> Layout:
    """Return the room with the label on crate ``marked`` (or on none).

    Each crate faces the robot's start, its front readable (with a label or not).

    >>> [p.spec.label_rgba is not None for p in layout("right").objects]
    [False, True]
    """
    objects = []
    for name, (x, y) in PLACES.items():
        spec = box(
            name,
            "crate",
            (0.3, 0.4, 0.3),
            (0.1, 0.3, 0.9, 1.0),
            label=name == marked,
            readable_front=True,
        )
        objects.append(Placed(spec, x, y, yaw=math.atan2(-y, -x)))
    return Layout(objects=tuple(objects))


def crates_world(*, marked: str | None = None, **kwargs: Any) -> CustomWorld:
    """Make the crates' world (``seed``, ``gui``, ``faults``... in ``kwargs``).

    Args:
        marked: The crate with the label (``left``, ``right`` or ``none``);
            None draws ``left`` or ``right`` from the reset's seed.
        **kwargs: The keywords of :class:`~worlds.custom.CustomWorld`.

    Raises:
        ValueError: If ``marked`` is none of :data:`MARKED`.
    """
    if marked is not None and marked not in MARKED:
        raise ValueError(f"marked must be one of {', '.join(MARKED)}, got {marked!r}")

    def scene(rng: np.random.Generator) -> Layout:
        return layout(marked or str(rng.choice(("left", "right"))))

    return CustomWorld(
        scene,
        name="crates",
        grounding=GROUNDING,
        descriptions=DESCRIPTIONS,
        pddl=(HERE / "domain.pddl", HERE / "problem.pddl"),
        **kwargs,
    )


def marked_crate(world: CustomWorld) -> str | None:
    """Return the crate that truly carries the label, or None. EVALUATOR ONLY."""
    return next(
        (n for n, o in world._objects.items() if o.spec.label_rgba is not None), None
    )
