"""End to end: a kitchen that contradicts "one cup holds coffee" never succeeds.

The coffee task says "the cup of coffee": a definite description, one cup of the
two. In a custom world with two cups of chocolate there is none; with two cups
of coffee there is no *one*. The executor may sense, compare and infer, but a
run in such a world must fail honestly, whatever the nose's noise. The worlds
are the coffee kitchen rebuilt with ``worlds.custom``, only the odours changed.
"""

import numpy as np
import pytest

import worlds
from executor.runner import run_in_world
from executor.scenarios import scenario
from executor.trace import Trace
from worlds.coffee import DESCRIPTIONS, GROUNDING, ODOURS, CoffeeWorld
from worlds.custom import CustomWorld, box, cylinder
from worlds.geometry import Pose2D
from worlds.layout import Layout, Placed, Scenery


def kitchen(drink: str):
    """Return a layout function: the coffee kitchen with both cups of ``drink``."""

    def layout(rng: np.random.Generator) -> Layout:
        floor = Scenery((1.5, 1.5, 0.01), (0.8, 0.0, -0.01), (0.6, 0.55, 0.5, 1.0))
        table = box(
            "table", "table", (0.4, 0.6, 0.36), (0.55, 0.35, 0.2, 1.0), surface=True
        )
        objects = [Placed(table, 1.2, 0.0)]
        rng.random()  # the coffee world's draw of which cup holds coffee
        expected = {"table": (1.2, 0.0)}
        for name, side in (("cup1", 1.0), ("cup2", -1.0)):
            cup = cylinder(
                name,
                "cup",
                0.04,
                0.1,
                (0.92, 0.92, 0.9, 1.0),
                odour=ODOURS[drink],
                graspable=True,
            )
            x = 0.95 + float(rng.uniform(-0.05, 0.05))
            y = side * 0.22 + float(rng.uniform(-0.05, 0.05))
            objects.append(Placed(cup, x, y, on="table"))
            expected[name] = (1.0, 0.0)
        return Layout(tuple(objects), (floor,), Pose2D(0.0, 0.0, 0.0), expected)

    return layout


def run_kitchen(drink: str, seed: int, noise_scale: float):
    world = CustomWorld(
        kitchen(drink),
        name="coffee",
        grounding=GROUNDING,
        descriptions=DESCRIPTIONS,
        pddl=(
            "worlds/coffee/domain.pddl",
            "worlds/coffee/problem.pddl",
        ),
        robot=CoffeeWorld.default_robot(),
        seed=seed,
        faults=worlds.Faults(noise_scale=noise_scale),
    )
    trace = Trace()
    with world:
        report = run_in_world(scenario("coffee"), world, seed, "absolute", trace=trace)
        return report, world.held_object(), trace


@pytest.mark.parametrize("noise_scale", [1.0, 2.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_cups_of_chocolate_are_never_the_cup_of_coffee(seed, noise_scale):
    report, held, trace = run_kitchen("chocolate", seed, noise_scale)
    assert not report.success, f"grasped {held} and reported success"
    assert held is None
    assert "coffee" in report.reason
    smelled = [r for r in trace.of_kind("acquisition") if r["sensor"] == "nose"]
    assert smelled, "the run failed before it smelled anything"


@pytest.mark.parametrize("noise_scale", [1.0, 2.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_cups_of_coffee_are_not_the_one_cup_of_coffee(seed, noise_scale):
    report, held, trace = run_kitchen("coffee", seed, noise_scale)
    assert not report.success, f"grasped {held} and reported success"
    assert held is None
