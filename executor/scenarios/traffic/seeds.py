"""The traffic experiment: referential correctness over seeds, with and without the veto.

``python -m executor.scenarios.traffic.seeds [--seeds N] [--json]`` runs the traffic
scenario for seeds 0..N-1, once with the road-topology constraint and once without,
and prints per-seed figures and their summary: the share of frames whose anchor is
grounded on car1 (or on a prediction from car1), the wrong switches to car2, the
vetoes, the frames per run and the wall-clock time per run.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from typing import Any

from executor.runner import PlanCache, run_scenario
from executor.scenarios.traffic import SCENARIO


def run_seeds(seeds: Sequence[int], constraint: bool) -> list[dict[str, Any]]:
    """Run the traffic scenario for every seed; return each run's JSON plus seconds."""
    plans = PlanCache()
    rows = []
    for seed in seeds:
        start = time.perf_counter()
        options = None if constraint else {"no_constraint": True}
        report = run_scenario(SCENARIO, seed, plans=plans, options=options)
        row = report.to_json()
        row["seconds"] = round(time.perf_counter() - start, 2)
        rows.append(row)
    return rows


def summarise(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Return the summary of one arm of the experiment.

    A run that followed no frame has no correctness (None): it is counted in
    ``undefined`` and left out of the correctness figures, which are None when
    no run followed a frame.

    >>> row = {"success": True, "frames": 10, "referential_correctness": 1.0,
    ...   "wrong_frames": 0, "wrong_switches": 0, "vetoed": 3, "seconds": 2.0}
    >>> empty = {**row, "frames": 0, "referential_correctness": None}
    >>> s = summarise([row, empty])
    >>> s["seeds"], s["undefined"], s["referential_correctness"], s["min_correctness"]
    (2, 1, 1.0, 1.0)
    """
    frames = sum(r["frames"] for r in rows)
    wrong = sum(r["wrong_frames"] for r in rows)
    n = len(rows)
    defined = [
        r["referential_correctness"]
        for r in rows
        if r["referential_correctness"] is not None
    ]
    return {
        "seeds": n,
        "successes": sum(bool(r["success"]) for r in rows),
        "frames": frames,
        "referential_correctness": round(1.0 - wrong / frames, 4) if frames else None,
        "min_correctness": min(defined, default=None),
        "undefined": n - len(defined),
        "seeds_with_wrong_switch": sum(r["wrong_switches"] > 0 for r in rows),
        "switched_by_reacquire": sum(
            r.get("first_wrong_by") == "reacquire" for r in rows
        ),
        "wrong_switches": sum(r["wrong_switches"] for r in rows),
        "wrong_frame_share": round(wrong / frames, 4) if frames else 0.0,
        "vetoes_per_run": round(sum(r["vetoed"] for r in rows) / n, 2) if n else 0.0,
        "frames_per_run": round(frames / n, 1) if n else 0.0,
        "seconds_per_run": round(sum(r["seconds"] for r in rows) / n, 2) if n else 0.0,
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Run both arms and print the table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1")
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    seeds = range(args.seeds)
    arms = {"constraint": run_seeds(seeds, True), "none": run_seeds(seeds, False)}
    result: dict[str, dict[str, Any]] = {
        name: {"summary": summarise(rows), "runs": rows} for name, rows in arms.items()
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    for name, arm in result.items():
        print(f"{name}:")
        for r in arm["runs"]:
            value = r["referential_correctness"]
            shown = "undefined" if value is None else f"{value:.3f}"
            print(
                f"  seed {r['seed']:>2}: correct {shown} "
                f"switches {r['wrong_switches']} vetoes {r['vetoed']:>2} "
                f"reacquired {r['reacquired']} frames {r['frames']} "
                f"{r['seconds']:.1f} s {'' if r['success'] else 'FAILED'}"
            )
        print("  summary:", json.dumps(arm["summary"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
