"""The custom-domain example of executor/README.md runs as written."""

import contextlib
import io
import math
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "executor" / "README.md"


def example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) == 1
    return blocks[0]


def test_the_example_is_about_thirty_lines() -> None:
    assert 20 <= len(example().strip().splitlines()) <= 40


def test_the_custom_domain_example_runs_and_reaches_its_goal() -> None:
    namespace: dict = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example(), str(README), "exec"), namespace)  # noqa: S102
    outcome, world = namespace["outcome"], namespace["world"]
    assert outcome.success, outcome.reason
    pose = world.pose_belief()
    # it ends at the stand-off from the marked crate (odometry is exact here)
    assert math.hypot(pose.x - 2.0, pose.y + 0.4) == pytest.approx(1.0, abs=1e-6)
    assert out.getvalue().split()[0] == "True"
