"""The coffee scenario (seed 001, Sec. 1): a task stated over the world's domain."""

from executor.scenario import Command, Experiment, Scenario, worlds_folder

#: The task: "fetch my cup of coffee". The symbol is new to the world model: a
#: definite description whose odour the camera cannot see.
TASK = """(define (problem fetch-the-coffee)
  (:domain coffee)
  (:objects the-coffee-cup - cup)
  (:init (on-table the-coffee-cup) (handempty) (coffee the-coffee-cup))
  (:goal (holding the-coffee-cup)))
"""

SCENARIO = Scenario(
    name="coffee",
    help="fetch the cup of coffee, told from chocolate by smell (seed 001, Sec. 1)",
    world="worlds.coffee:CoffeeWorld",
    figures="executor.scenarios.coffee.figures:figures",
    pddl=worlds_folder("coffee"),
    task=TASK,
    descriptions={
        "the-coffee-cup": {"type": "cup", "predicates": frozenset({"white", "coffee"})}
    },
    standoff={"cup": 0.45},
    truth="executor.scenarios.coffee.truth:truth",
    commands=(
        Command(
            "nose",
            "seed 001, Sec. 5.2: collect labelled nose readings in coffee worlds, "
            "train the calibrated smell classifier, report it and write the model",
            "executor.scenarios.coffee.command:add_arguments",
            "executor.scenarios.coffee.command:run",
        ),
    ),
    experiments=(
        Experiment(
            "coffee",
            "seed 001, Sec. 1: the cup of coffee, disambiguated by the nose",
            "executor.scenarios.coffee.experiment:run",
        ),
    ),
)
