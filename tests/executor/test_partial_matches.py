"""Runs that tempt a false success, seen from anchoring: a partial match is a hypothesis.

The coffee world under these knobs shows, in its first image, either one cup of
two (miss 0.3, seeds 4 and 7) or a noisy saturation that puts one cup outside
Find's margin (noise x2, seed 3). ``find`` grounds a cup there without smelling it
(taken as it is, the robot would grasp the chocolate on some seeds);
``find_verified`` answers Hypotheses that name the unsmelled "coffee". The images
are the oracle detector's (its draws make these situations on these seeds and
knobs).
"""

import pytest

import anchoring
import worlds
from executor.percepts import convert_all
from executor.scenarios import SCENARIOS
from executor.symbols import symbol_table


def first_image(seed: int, **knobs):
    spec = SCENARIOS["coffee"]
    faults = worlds.Faults(**knobs)
    with worlds.make_world(
        "coffee", seed=seed, faults=faults, detector="oracle"
    ) as world:
        table = symbol_table(
            world.grounding(), {**world.descriptions(), **spec.descriptions}
        )
        raw = world.sense(worlds.CameraRequest("cup"))
        percepts = convert_all(raw, world.pose_belief(), table.vectors)
    return table, table.description("the-coffee-cup"), percepts


@pytest.mark.parametrize(
    "seed, knobs, visible",
    [(4, {"miss": 0.3}, 1), (7, {"miss": 0.3}, 1), (3, {"noise_scale": 2.0}, 2)],
)
def test_the_unsmelled_cup_is_a_hypothesis_not_an_anchor(seed, knobs, visible):
    table, description, percepts = first_image(seed, **knobs)
    assert len(percepts) == visible
    partial = anchoring.find("c", description, percepts, table.grounding)
    assert isinstance(partial, anchoring.Anchor)  # grounded, "coffee" unobserved
    assert anchoring.missing_predicates(partial) == {"coffee"}
    strict = anchoring.find_verified("c", description, percepts, table.grounding)
    assert isinstance(strict, anchoring.Hypotheses)
    assert strict.status is anchoring.HypothesisStatus.HYPOTHESIS
    assert len(strict) == visible and strict.missing == {"coffee"}
    assert anchoring.rank_sensing(strict)[0].predicate == "coffee"
