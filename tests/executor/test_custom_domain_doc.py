"""The example of docs/custom-domain.md runs as written."""

import contextlib
import io
import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[2] / "docs" / "custom-domain.md"


def example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", PAGE.read_text(), re.S)
    assert len(blocks) == 1
    return blocks[0]


def test_the_example_is_about_forty_lines() -> None:
    assert 30 <= len(example().strip().splitlines()) <= 45


def test_the_custom_domain_example_runs_and_reaches_its_goal() -> None:
    namespace: dict = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example(), str(PAGE), "exec"), namespace)  # noqa: S102
    outcome = namespace["outcome"]
    assert outcome.success, outcome.reason
    # the unlabelled crate was looked at, then the robot drove to the other one
    assert outcome.steps == 3
    # the goal check then read the inferred label of the other crate
    assert dict(outcome.observations) == {"marked left": False, "marked right": True}
    assert out.getvalue().split()[:2] == ["True", "3"]
