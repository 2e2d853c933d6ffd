"""The suitcase scenario (seed 001, Sec. 4.1): the default skills, one experiment.

``--variant seed`` plans the seed paper's own formulation
(``worlds/suitcase/problem-seed.pddl``: labels unknown on every case, none
stated to have one) with ``(:fail)`` leaves, in a world where b, c or neither
carries the label. The default variant's problem states that exactly one of b
and c is labelled (a ``oneof``), and its world labels one of them.
"""

from executor.arguments import Choice
from executor.scenario import Experiment, RunOption, Scenario, worlds_folder

#: The problem formulations (``worlds.suitcase.scenario``'s ``VARIANTS``, which
#: importing would load the simulator; a test keeps them equal).
VARIANT = Choice(("default", "seed"))

SCENARIO = Scenario(
    name="suitcase",
    help="find the small black suitcase with a white label (seed 001, Sec. 4.1)",
    world="worlds.suitcase:SuitcaseWorld",
    pddl=worlds_folder("suitcase"),
    # From 1.15 m a small case is in full view (its region ends some 20 px above
    # the head camera's lower image border) and its front within the 1.5 m
    # reading range; from 1 m the border cuts its bottom, and the pixel
    # detector reads no label on a face cut by the border.
    standoff={"suitcase": 1.15},
    # The cases stand with their fronts, where a label is, toward the robot's
    # start (worlds/suitcase): a face turned elsewhere shows no label whether
    # the case has one or not.
    label_side={"suitcase": (0.0, 0.0)},
    options={
        "variant": RunOption(
            f"the problem's formulation, {VARIANT.bounds()} (seed: the seed paper's, "
            "labels unknown on every case)",
            VARIANT,
            "variant",
            metavar="NAME",
        )
    },
    allow_fail=True,
    anchoring="executor.scenarios.suitcase.motion:ANCHORING",
    truth="executor.scenarios.suitcase.truth:truth",
    experiments=(
        Experiment(
            "suitcase",
            "seed 001, Sec. 4.1: the conditional plan to the labelled suitcase",
            "executor.scenarios.suitcase.experiment:run",
        ),
    ),
)
