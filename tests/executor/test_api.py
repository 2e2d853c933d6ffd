"""run_problem: skills given extend the defaults (or replace them); write_report."""

import pytest

from executor.api import run_problem, write_report
from executor.errors import SetupError
from executor.skills import Skill, SkillResult, observe
from executor.trace import Trace
from tests.executor.test_goal_timing import (
    ACTIONS,
    DESCRIPTIONS,
    DOMAIN,
    GROUNDING,
    PROBLEM,
    boxes,
)


def counted(log: list[str]):
    """Return a one-argument label reader that notes each box it looks at."""

    def run(ctx, call) -> SkillResult:
        log.append(call.args[0])
        return observe(ctx, call)

    return Skill(run, senses={"label"})


def run(world, **kwargs):
    return run_problem(
        DOMAIN,
        PROBLEM,
        world,
        grounding=GROUNDING,
        descriptions=DESCRIPTIONS,
        **kwargs,
    )


def test_skills_given_are_added_to_the_defaults() -> None:
    looked: list[str] = []
    world = boxes("gbox")
    outcome = run(
        world,
        skills={"peek": counted(looked)},
        actions={**ACTIONS, "look-in": ("peek", (1,))},
    )
    assert outcome.success, outcome.reason
    assert looked and world.held == "gbox"  # gonear and grasp are the defaults'


def test_default_skills_false_runs_with_the_skills_given_only() -> None:
    with pytest.raises(SetupError, match="gonear"):
        run(
            boxes("gbox"),
            skills={"peek": counted([])},
            default_skills=False,
            actions={**ACTIONS, "look-in": ("peek", (1,))},
        )


def test_the_report_of_a_run_is_written(tmp_path) -> None:
    trace = Trace()
    outcome = run(boxes("rbox"), actions=ACTIONS, trace=trace)
    page = write_report(tmp_path / "run.html", outcome, trace, name="keybox")
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and "anchorplan run: keybox" in text
    assert "has-key rbox: sensed" in text
