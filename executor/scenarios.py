"""The scenarios ``anchorplan run`` knows, registered explicitly (plain data).

No simulator is imported here, so ``anchorplan scenarios`` stays quick;
:mod:`executor.runner` runs them. A scenario names a world, the task's PDDL (the
world's files, or a task the executor states over the world's domain), extra
symbolic descriptions the task introduces, and the stand-off distances of its
skills.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

#: The task of the coffee scenario (seed 001, Section 1): "fetch my cup of coffee".
#: The symbol is new to the world model: a definite description whose odour the
#: camera cannot see.
COFFEE_TASK = """(define (problem fetch-the-coffee)
  (:domain coffee)
  (:objects the-coffee-cup - cup)
  (:init (on-table the-coffee-cup) (handempty) (coffee the-coffee-cup))
  (:goal (holding the-coffee-cup)))
"""


#: Run options a scenario may accept: name -> what it sets.
OPTIONS: dict[str, str] = {
    "books": "books per cart (the library's n)",
    "carts": "carts catalogued one after the other",
    "detection_failure": "probability that a head-camera acquisition fails",
}


@dataclass(frozen=True, slots=True)
class ScenarioSpec:
    """How to run one scenario.

    Attributes:
        world: Name of the world in ``worlds.WORLDS``.
        help: One line for ``anchorplan scenarios``.
        task: Problem text over the world's domain, or None for the world's problem.
        descriptions: Extra symbol -> ``{"type", "predicates"}`` the task uses.
        standoff: Object type -> stand-off distance (m) of ``gonear``.
        skills: Name of the skill set in ``executor.skillsets.SKILL_SETS``.
        options: Run options the scenario takes (``books``, ``carts``,
            ``detection_failure``; see :func:`executor.runner.world_params`).
        world_params: Parameters its world is made with unless an option says
            otherwise.
        retries: Head-camera acquisitions repeated after one returned nothing.
        signature: Attribute -> tolerance with which Reacquire compares a percept
            with what was perceived before; None keeps the anchoring default.
    """

    world: str
    help: str
    task: str | None = None
    descriptions: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    standoff: Mapping[str, float] = field(default_factory=dict)
    skills: str = "default"
    options: tuple[str, ...] = ()
    world_params: Mapping[str, Any] = field(default_factory=dict)
    retries: int = 0
    signature: Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        if not self.world or not self.help:
            raise ValueError("a scenario needs a world name and a help line")
        unknown = set(self.options) - set(OPTIONS)
        if unknown:
            raise ValueError(f"unknown scenario options {sorted(unknown)}")
        if self.retries < 0:
            raise ValueError(f"retries must be >= 0, got {self.retries}")
        object.__setattr__(
            self, "world_params", MappingProxyType(dict(self.world_params))
        )
        object.__setattr__(
            self, "descriptions", MappingProxyType(dict(self.descriptions))
        )
        object.__setattr__(self, "standoff", MappingProxyType(dict(self.standoff)))


#: Scenario name -> how to run it.
SCENARIOS: dict[str, ScenarioSpec] = {
    "suitcase": ScenarioSpec(
        "suitcase",
        "find the small black suitcase with a white label (seed 001, Sec. 4.1)",
        standoff={"suitcase": 1.0},
    ),
    "coffee": ScenarioSpec(
        "coffee",
        "fetch the cup of coffee, told from chocolate by smell (seed 001, Sec. 1)",
        task=COFFEE_TASK,
        descriptions={
            "the-coffee-cup": {
                "type": "cup",
                "predicates": frozenset({"white", "coffee"}),
            }
        },
        standoff={"cup": 0.45},
    ),
    "library": ScenarioSpec(
        "library",
        "catalogue the books of a cart, Tasks 1-5 per book (seed 000, Sec. III)",
        skills="library",
        options=("books", "carts", "detection_failure"),
        world_params={"n": 20},
        retries=5,
        # Colour only: a region's size changes with the viewpoint (the holder is
        # seen close up from its station, far off from the cart's) and with what
        # lies on it (a book on the holder, books leaving the cart).
        signature={"hsv": 0.1},
    ),
    "traffic": ScenarioSpec(
        "traffic",
        "follow car1 under the bridge while its twin crosses over it (seed 001, "
        "Sec. 4.2)",
    ),
}
