"""Shared builders for the anchoring tests: groundings and percepts of seed 001."""

from __future__ import annotations

import numpy as np

from anchoring.percept import Percept
from anchoring.predicates import (
    Categorical,
    Gaussian,
    Grounding,
    PredicateGrounding,
    Trapezoid,
)

COFFEE = (1.0, 0.0, 0.0)
CHOCOLATE = (0.0, 1.0, 0.0)


def scene_grounding() -> Grounding:
    """Groundings of the coffee-cup, suitcase and UAV scenarios of seed 001."""
    g = Grounding()
    for label in ("cup", "suitcase", "car"):
        g.register(label, PredicateGrounding("shape", Categorical({label: 1.0})))
    g.register("coffee", PredicateGrounding("odour", Gaussian(COFFEE, 0.3)))
    g.register("small", PredicateGrounding("size", Trapezoid(0.0, 0.0, 0.4, 0.6), 0))
    g.register("large", PredicateGrounding("size", Trapezoid(0.4, 0.6, 3.0, 5.0), 0))
    g.register("black", PredicateGrounding("hsv", Trapezoid(0.0, 0.0, 0.15, 0.3), 2))
    g.register("green", PredicateGrounding("hsv", Trapezoid(0.23, 0.28, 0.38, 0.43), 0))
    red = Trapezoid(-0.06, -0.03, 0.03, 0.06, period=1.0)
    g.register("red", PredicateGrounding("hsv", red, 0))
    # "red" for wine is a dark purplish red: a context-dependent grounding.
    wine_red = Trapezoid(0.8, 0.85, 0.95, 1.0)
    g.register("red", PredicateGrounding("hsv", wine_red, 0), "wine")
    g.register("white-label", PredicateGrounding("label", Categorical({"white": 1.0})))
    return g


def percept(
    pid: str,
    position,
    t: float = 0.0,
    std: float = 0.01,
    sensor: str = "camera",
    **attributes,
) -> Percept:
    """Return a percept at ``position`` with isotropic position noise ``std``."""
    pos = np.asarray(position, dtype=float)
    return Percept(
        pid,
        sensor,
        t,
        {"position": pos, **attributes},
        {"position": np.eye(pos.size) * std**2},
    )


def cup(pid: str, position, t: float = 0.0, odour=None, **extra) -> Percept:
    """Return a cup percept, smelled only if ``odour`` is given."""
    attributes = {"shape": "cup", "size": np.array([0.08, 0.08, 0.1]), **extra}
    if odour is not None:
        attributes["odour"] = np.asarray(odour, dtype=float)
    return percept(pid, position, t, **attributes)


def suitcase(pid: str, position, size: float, hsv, t: float = 0.0, **extra) -> Percept:
    """Return a suitcase percept."""
    return percept(
        pid,
        position,
        t,
        shape="suitcase",
        size=np.array([size, size * 0.3, size * 0.7]),
        hsv=np.asarray(hsv, dtype=float),
        **extra,
    )


def car(pid: str, position, t: float, std: float = 0.5) -> Percept:
    """Return a car percept seen from the UAV (metres, 2D)."""
    return percept(pid, position, t, std=std, shape="car")
