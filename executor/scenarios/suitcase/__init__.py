"""The suitcase scenario (seed 001, Sec. 4.1): the default skills, one experiment."""

from executor.scenario import Experiment, Scenario, worlds_folder

SCENARIO = Scenario(
    name="suitcase",
    help="find the small black suitcase with a white label (seed 001, Sec. 4.1)",
    world="suitcase",
    pddl=worlds_folder("suitcase"),
    standoff={"suitcase": 1.0},
    truth="executor.scenarios.suitcase.truth:truth",
    experiments=(
        Experiment(
            "suitcase",
            "seed 001, Sec. 4.1: the conditional plan to the labelled suitcase",
            "executor.scenarios.suitcase.experiment:run",
        ),
    ),
)
