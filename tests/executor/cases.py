"""Tiny named cases shared by the executor tests: tables and scripted scenes."""

from __future__ import annotations

from typing import Any

from executor.core.config import ExecutorConfig
from executor.core.executor import Executor
from executor.double import ScriptedObject, ScriptedWorld
from executor.knowledge import KnowledgeBase
from executor.port import WorldPort
from executor.symbols import SymbolTable, symbol_table
from executor.trace import Trace
from executor.verification import PHASES

GROUNDING = {
    "box": {
        "small": {
            "attribute": "size",
            "membership": "trapezoid",
            "params": (0, 0, 0.5, 0.7),
        },
        "large": {
            "attribute": "size",
            "membership": "trapezoid",
            "params": (0.6, 0.8, 3, 3),
        },
        "red": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (-30, -10, 10, 30),
            "period": 360.0,
        },
        "tagged": {"attribute": "label", "membership": "flag", "params": (0.5,)},
        "sweet": {
            "attribute": "odour",
            "membership": "prototype",
            "params": {
                "prototype": (1.0, 0.0, 0.0, 0.0),
                "sd": 0.2,
                "channels": ("odour_0", "odour_1", "odour_2", "odour_3"),
            },
        },
    }
}

DESCRIPTIONS = {
    "big": {"type": "box", "predicates": frozenset({"large"})},
    "p": {"type": "box", "predicates": frozenset({"small", "red"})},
    "q": {"type": "box", "predicates": frozenset({"small", "red"})},
    "the-sweet-box": {"type": "box", "predicates": frozenset({"small", "sweet"})},
}


def table() -> SymbolTable:
    """Return the symbol table of the cases."""
    return symbol_table(GROUNDING, DESCRIPTIONS)


def boxes(tagged: str = "q", sweet: str = "p", **kwargs) -> ScriptedWorld:
    """Return a scene: one large box, two small red ones (one tagged, one sweet)."""
    small = {"size": 0.3, "hue": 5.0}
    return ScriptedWorld(
        [
            ScriptedObject("big", "box", (3.0, 0.8, 0.3), {"size": 1.0, "hue": 120.0}),
            ScriptedObject(
                "p",
                "box",
                (3.0, 0.0, 0.8),
                small,
                label=tagged == "p",
                odour=(1.0, 0.1, 0.0, 0.0) if sweet == "p" else (0.0, 1.0, 0.2, 0.0),
                graspable=True,
            ),
            ScriptedObject(
                "q",
                "box",
                (3.0, -0.8, 0.8),
                small,
                label=tagged == "q",
                odour=(1.0, 0.1, 0.0, 0.0) if sweet == "q" else (0.0, 1.0, 0.2, 0.0),
                graspable=True,
            ),
        ],
        **kwargs,
    )


#: A suitcase-like domain over the boxes: go near, read the tag.
DOMAIN = """(define (domain boxes)
  (:requirements :strips :typing :conditional-effects :contingent)
  (:types box)
  (:predicates (small ?x - box) (red ?x - box) (tagged ?x - box) (near ?x - box))
  (:action gonear
    :parameters (?x - box)
    :effect (and (near ?x)
                 (forall (?y - box) (when (not (= ?y ?x)) (not (near ?y))))))
  (:action observe
    :parameters (?x - box)
    :precondition (near ?x)
    :observe (tagged ?x)))
"""

PROBLEM = """(define (problem boxes-1)
  (:domain boxes)
  (:objects p q - box)
  (:init (small p) (red p) (small q) (red q) (oneof (tagged p) (tagged q)))
  (:goal (exists (?x - box) (and (small ?x) (tagged ?x) (near ?x)))))
"""


def build(
    world: WorldPort,
    table: SymbolTable,
    *,
    knowledge: KnowledgeBase | None = None,
    trace: Trace | None = None,
    **config: Any,
) -> Executor:
    """Return an executor with the default phases; ``config``: ExecutorConfig's fields."""
    return Executor(
        world,
        table,
        ExecutorConfig(**config),
        knowledge=knowledge,
        trace=trace,
        phases=PHASES,
    )
