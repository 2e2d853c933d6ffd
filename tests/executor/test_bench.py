import json

import pytest

from executor.bench import chain_plan, run_bench
from executor.cli import main
from planner.plan import plan_stats


def test_the_chain_plan_visits_every_box() -> None:
    stats = plan_stats(chain_plan(4))
    assert stats.sensing == 3 and stats.depth == 7


def test_the_bench_runs_every_step_and_separates_world_time() -> None:
    result = run_bench(boxes=3, runs=2)
    assert result.steps == 2 * 5  # gonear+observe for b0, b1, then gonear b2
    assert 0.0 <= result.world_s <= result.total_s


def test_bench_executor_json(capsys) -> None:
    assert main(["bench", "executor", "--json", "--runs", "1"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"overhead_ms_per_step"} and data["overhead_ms_per_step"] >= 0


def test_bench_relations_json(monkeypatch, capsys) -> None:
    from anchoring.relations import bench

    real = bench.benchmark_reanchor
    monkeypatch.setattr(
        bench, "benchmark_reanchor", lambda repeats, seed: real((10,), repeats, seed)
    )
    assert main(["bench", "relations", "--json", "--repeats", "1"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["results"][0]["n"] == 10 and data["results"][0]["reanchor_ms"] > 0


@pytest.mark.parametrize(("boxes", "runs"), [(1, 1), (3, 0)])
def test_bad_bench_parameters_exit_2(boxes, runs, capsys) -> None:
    argv = ["bench", "executor", "--boxes", str(boxes), "--runs", str(runs)]
    assert main(argv) == 2
    assert capsys.readouterr().err


def test_benchmark_pairs_take_problem_files_of_any_name(tmp_path) -> None:
    from executor.commands.bench_planner import benchmark_pairs

    (tmp_path / "INDEX.md").write_text(
        "| domain | instance | domain file | problem file | as-is |\n"
        "| --- | --- | --- | --- | --- |\n"
        "| clog | clog5 | clog/clog5/d.pddl | clog/clog5/p.pddl | ok |\n"
        "| elog | elog5 | elog/elog5/domain.pddl | elog/elog5/pfile5 | ok |\n"
    )
    pairs = benchmark_pairs(tmp_path)
    assert [name for name, _, _ in pairs] == ["clog/clog5", "elog/elog5"]
    assert pairs[1][2] == tmp_path / "elog/elog5/pfile5"


def test_the_shared_index_lists_all_112_pairs() -> None:
    from executor.commands.bench_planner import DEFAULT_DIR, benchmark_pairs

    if not (DEFAULT_DIR / "INDEX.md").is_file():
        pytest.skip("the shared benchmark set is not beside the checkout")
    pairs = benchmark_pairs(DEFAULT_DIR)
    assert len(pairs) == 112
    assert all(d.is_file() and p.is_file() for _, d, p in pairs)
