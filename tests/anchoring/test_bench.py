import argparse
import json

import numpy as np
import pytest

from anchoring.bench import bench_grounding, make_scene, run_benchmark
from anchoring.cycle import CycleParams, run_cycle
from anchoring.matching import index_descriptions
from anchoring.table import PerceptTable
from anchoring.track import stack_states
from executor.commands import bench_anchoring


def test_benchmark_cycle_assigns_every_anchor_its_own_percept():
    scene = make_scene(50, np.random.default_rng(4))
    g = bench_grounding()
    x, P, has = stack_states(scene.anchors)
    index = index_descriptions([a.description for a in scene.anchors], g)
    table = PerceptTable.from_percepts(scene.percepts)
    result = run_cycle(x, P, has, index, table, scene.dt, g, CycleParams())
    np.testing.assert_array_equal(result.assigned, scene.truth)
    assert np.all(
        np.trace(result.P[:, :3, :3], axis1=1, axis2=2)
        < np.trace(result.predicted_P[:, :3, :3], axis1=1, axis2=2)
    )


def test_run_benchmark_reports_the_documented_fields():
    figures = run_benchmark([3, 7], repeats=2)
    assert [r["n"] for r in figures["results"]] == [3, 7]
    for row in figures["results"]:
        assert row["cycle_ms"] > 0 and row["full_ms"] > 0 and row["correct"] == 1.0


def parse(*argv):
    parser = argparse.ArgumentParser()
    bench_anchoring.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_cli_prints_json(capsys):
    assert bench_anchoring.run(parse("--json", "--sizes", "4", "--repeats", "2")) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["results"][0]["n"] == 4 and "cycle_ms" in out["results"][0]


def test_cli_prints_a_table(capsys):
    assert bench_anchoring.run(parse("--sizes", "4", "--repeats", "2")) == 0
    assert "cycle ms" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [("--sizes", "0"), ("--repeats", "0")])
def test_cli_bad_input_is_exit_code_2(argv, capsys):
    with pytest.raises(SystemExit) as error:
        parse(*argv)
    assert error.value.code == 2
    assert f"argument {argv[0]}: must be in 1.." in capsys.readouterr().err
