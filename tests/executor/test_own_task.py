"""A task of one's own, made the way docs/custom-task.md makes one, with no prior.

A pantry: three cans (yellow, orange, teal) stand 0.2 m apart on a cabinet with two
cans of other colours (a red one beside the orange), the cabinet anywhere around
the robot, which starts off the origin. One of the three carries a sticker on its
front; take the stickered can. No expected position is given: a can out of view is
searched for. The goal's sticker atom is checked with the can about to be held, and
every run is scored against the world's truth (the can the gripper holds).
"""

import math

import pytest

from executor.api import run_problem
from executor.skills import SkillConfig
from worlds.custom import CustomWorld, box, cylinder
from worlds.geometry import Pose2D
from worlds.layout import Layout, Placed, Scenery

DOMAIN = """(define (domain pantry)
  (:requirements :strips :typing :conditional-effects :contingent)
  (:types robot can)
  (:predicates (yellow ?c - can) (orange ?c - can) (teal ?c - can)
               (stickered ?c - can) (at-can ?r - robot ?c - can)
               (in-hand ?r - robot ?c - can) (hand-empty ?r - robot))
  (:action approach :parameters (?r - robot ?c - can)
    :effect (and (at-can ?r ?c)
                 (forall (?d - can) (when (not (= ?d ?c)) (not (at-can ?r ?d))))))
  (:action inspect :parameters (?r - robot ?c - can) :precondition (at-can ?r ?c)
    :observe (stickered ?c))
  (:action take :parameters (?r - robot ?c - can)
    :precondition (and (at-can ?r ?c) (hand-empty ?r))
    :effect (and (in-hand ?r ?c) (not (hand-empty ?r)))))"""
PROBLEM = """(define (problem pantry-1) (:domain pantry)
  (:objects me - robot lemon tangerine sea - can)
  (:init (hand-empty me) (yellow lemon) (orange tangerine) (teal sea)
         (oneof (stickered lemon) (stickered tangerine) (stickered sea)))
  (:goal (exists (?c - can) (and (stickered ?c) (in-hand me ?c)))))"""

CANS = {
    "lemon": (0.95, 0.85, 0.15, 1.0),
    "tangerine": (0.95, 0.50, 0.10, 1.0),
    "sea": (0.10, 0.65, 0.65, 1.0),
    "cherry": (0.80, 0.08, 0.12, 1.0),
    "plum": (0.45, 0.15, 0.55, 1.0),
}
GROUNDING = {
    "can": {
        "yellow": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (36.0, 43.0, 66.0, 74.0),
            "period": 360.0,
        },
        "orange": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (12.0, 18.0, 35.0, 42.0),
            "period": 360.0,
        },
        "teal": {
            "attribute": "hue",
            "membership": "trapezoid",
            "params": (160.0, 168.0, 192.0, 200.0),
            "period": 360.0,
        },
        "stickered": {"attribute": "label", "membership": "flag", "params": (0.5,)},
    }
}
DESCRIPTIONS = {
    "lemon": {"type": "can", "predicates": frozenset({"yellow"})},
    "tangerine": {"type": "can", "predicates": frozenset({"orange"})},
    "sea": {"type": "can", "predicates": frozenset({"teal"})},
}
ACTIONS = {
    "approach": ("gonear", (1,)),
    "inspect": ("observe", (1,)),
    "take": ("grasp", (1,)),
}
FLOOR = Scenery((4.0, 4.0, 0.01), (0.0, 0.0, -0.01), (0.6, 0.6, 0.55, 1.0))


def pantry(sticker: str):
    """Return the layout function: the cabinet somewhere around the robot's start."""

    def layout(rng):
        start = Pose2D(0.5, -0.5, float(rng.uniform(-math.pi, math.pi)))
        bearing = start.yaw + rng.uniform(-2.8, 2.8)
        distance = rng.uniform(1.6, 2.3)
        x = start.x + distance * math.cos(bearing)
        y = start.y + distance * math.sin(bearing)
        facing = bearing + math.pi
        cabinet = box(
            "cabinet", "cabinet", (0.4, 1.3, 0.45), (0.35, 0.3, 0.3, 1.0), surface=True
        )
        placed = [Placed(cabinet, x, y, yaw=facing)]
        order = ["cherry", "tangerine", "lemon", "sea", "plum"]
        middle = order[1:4]
        rng.shuffle(middle)  # the red and the purple can stay at the ends
        order[1:4] = middle
        along = (-math.sin(facing), math.cos(facing))
        for slot, name in enumerate(order):
            spec = cylinder(
                name,
                "can",
                0.05,
                0.14,
                CANS[name],
                label=name == sticker,
                readable_front=True,
                graspable=name in DESCRIPTIONS,
            )
            offset = 0.2 * (slot - 2)
            placed.append(
                Placed(
                    spec,
                    x + offset * along[0],
                    y + offset * along[1],
                    yaw=facing,
                    on="cabinet",
                )
            )
        return Layout(objects=tuple(placed), scenery=(FLOOR,), start=start)

    return layout


def take_the_stickered_can(seed: int) -> tuple[bool, str | None, str, object]:
    sticker = ("lemon", "tangerine", "sea")[seed % 3]
    with CustomWorld(
        pantry(sticker), name="pantry", grounding=GROUNDING, seed=seed
    ) as world:
        outcome = run_problem(
            DOMAIN,
            PROBLEM,
            world,
            grounding=GROUNDING,
            descriptions=DESCRIPTIONS,
            actions=ACTIONS,
            skill_config=SkillConfig(standoff={"can": 0.85}),
        )
        return outcome.success, world.held_object(), sticker, outcome


def check(seed: int) -> None:
    success, held, sticker, outcome = take_the_stickered_can(seed)
    assert success, f"seed {seed}: {outcome.reason}"  # type: ignore[attr-defined]
    assert held == sticker, f"seed {seed}: holds {held}, the sticker is on {sticker}"
    (atom,) = [g for g in outcome.goal if g.atom == f"stickered {sticker}"]  # type: ignore[attr-defined]
    assert atom.status == "sensed" and atom.holds


@pytest.mark.parametrize("seed", [3000, 3001])
def test_the_stickered_can_is_taken(seed: int) -> None:
    check(seed)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3000, 3010))
def test_ten_seeds_ten_true_successes(seed: int) -> None:
    check(seed)
