"""The traffic scenario (seed 001, Sec. 4.2): the car under the bridge.

Its extension (:mod:`executor.scenarios.traffic.extension`) adds the ``follow``
skill, the road nodes as map symbols, the road-topology constraint and the
bridge-exit prediction, all of which need the world's road graph.
"""

from executor.scenario import Experiment, RunOption, Scenario, worlds_folder

SCENARIO = Scenario(
    name="traffic",
    help="follow car1 under the bridge while its twin crosses over it (seed 001, "
    "Sec. 4.2)",
    world="worlds.traffic:TrafficWorld",
    figures="executor.scenarios.traffic.figures:figures",
    pddl=worlds_folder("traffic"),
    anchoring="executor.scenarios.traffic.extension:ANCHORING",
    extension="executor.scenarios.traffic.extension:TrafficExtension",
    options={
        "no_constraint": RunOption(
            "switch the road constraints off (topology and footprint; to measure them)",
            bool,
            extension_param="constraint",
            flag=True,
            constant=False,
        )
    },
    summary="executor.scenarios.traffic.summary:SUMMARY",
    experiments=(
        Experiment(
            "traffic",
            "seed 001, Sec. 4.2: car 1 followed under the bridge, car 2 vetoed by "
            "the roads",
            "executor.scenarios.traffic.experiment:run",
        ),
    ),
    planner_benchmark=False,
    truth="executor.scenarios.traffic.truth:truth",
)
