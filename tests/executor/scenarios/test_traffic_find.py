"""Find tells the two look-alike cars apart by where the problem places each.

Both cars are red and small; from the helicopter's start the pixel detector sees
car1 on the lower road and a part of car2, cut by the image border, whose region
can show an axis across its road. Only the start nodes (``(at car1 west)``,
``(at car2 south)``) tell them apart, as the world's expected positions.
"""

import pytest

import anchoring
from executor.percepts import convert
from executor.resolution.priors import expected_all
from executor.symbols import convert_descriptions, convert_grounding
from worlds.contract import CameraRequest
from worlds.traffic import DESCRIPTIONS, GROUNDING, TrafficWorld

#: A seed whose first image holds both cars, car2 cut by the border, matching alike.
SEED = 600


def _source(world: TrafficWorld, percept: anchoring.Percept) -> str | None:
    """Return the car that produced ``percept`` (the evaluator's record)."""
    return world.percept_source(int(percept.id.split(":")[1]))


@pytest.mark.parametrize("car", ["car1", "car2"])
def test_the_start_prior_makes_find_take_each_car_not_its_look_alike(car) -> None:
    grounding, _ = convert_grounding(GROUNDING)
    descriptions, _ = convert_descriptions(DESCRIPTIONS)
    description = descriptions[car]
    with TrafficWorld(seed=SEED, detector="pixels") as world:
        pose = world.pose_belief()
        percepts = [convert(p, pose) for p in world.sense(CameraRequest("car"))]
        degrees = [
            anchoring.match(description, p.attributes, grounding).possibility
            for p in percepts
        ]
        assert len(percepts) == 2 and min(degrees) == 1.0  # colour and size tie
        prior = expected_all(world.expected_positions())[car].prior()
        found = anchoring.find(car, description, percepts, grounding, prior=prior)
        assert isinstance(found, anchoring.Anchor) and found.percept is not None
        assert _source(world, found.percept) == car
