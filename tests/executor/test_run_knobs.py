"""The fault knobs on every scenario: taken, passed to the world, or refused."""

from dataclasses import replace

import pytest

import worlds
from executor.cli import main
from executor.errors import SetupError
from executor.runner import world_params
from executor.scenario import FAULT_OPTIONS
from executor.scenarios import SCENARIOS
from worlds.knobs import KNOBS as TABLE

KNOBS = {
    "noise_scale": 2.0,
    "miss": 0.1,
    "detection_failure": 0.2,
    "false_positives": 1.0,
}


def test_the_run_options_are_the_knob_table() -> None:
    assert FAULT_OPTIONS == tuple(k.name for k in TABLE)
    assert FAULT_OPTIONS[:4] == (
        "noise_scale",
        "miss",
        "detection_failure",
        "false_positives",
    )


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_every_scenario_passes_the_knobs_to_its_world(name: str) -> None:
    spec = SCENARIOS[name]
    params = world_params(spec, KNOBS)
    assert params["faults"] == worlds.Faults(**KNOBS)
    with spec.make_world(seed=0, **params) as world:
        assert world.faults == worlds.Faults(**KNOBS)
        assert world.camera_config.miss_probability >= 0.1
        assert world.camera_config.failure_probability >= 0.2


def test_no_knob_given_leaves_the_world_as_it_was() -> None:
    assert "faults" not in world_params(SCENARIOS["coffee"], dict.fromkeys(KNOBS))


def test_a_world_that_cannot_apply_a_knob_says_so() -> None:
    spec = replace(SCENARIOS["coffee"], faults=("noise_scale",))
    assert world_params(spec, {"noise_scale": 3.0})["faults"].noise_scale == 3.0
    with pytest.raises(SetupError, match="cannot apply --miss"):
        world_params(spec, {"miss": 0.3})


def test_a_knob_out_of_range_is_exit_2(capsys) -> None:
    assert main(["run", "traffic", "--detection-failure", "1.0"]) == 2
    err = capsys.readouterr().err
    assert "argument --detection-failure: detection_failure must be in [0, 1)" in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--disturb", "shuffle"], "disturb must be one of none, swap, move, remove"),
        (["--disturb-rate", "2"], "disturb_rate (--disturb-rate) needs disturb (--disturb)"),
        (["--disturb", "swap", "--disturb-rate", "-1"], "disturb_rate must be"),
    ],
)
def test_a_bad_disturbance_is_one_line_and_exit_2(capsys, argv, named) -> None:
    assert main(["run", "coffee", *argv]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1
