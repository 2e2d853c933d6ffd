"""docs/custom-task.md runs as written: its PDDL saved, its Python blocks in order."""

import contextlib
import io
import os
import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "custom-task.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", DOC.read_text(), re.S)


def test_the_tutorial_runs_end_to_end(tmp_path: Path) -> None:
    for text in blocks("pddl"):
        name = text.splitlines()[0].removeprefix(";").strip()
        (tmp_path / name).write_text(text, encoding="utf-8")
    namespace: dict = {}
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with contextlib.redirect_stdout(out):
            for number, code in enumerate(blocks("python")):
                exec(compile(code, f"{DOC.name} block {number}", "exec"), namespace)
    finally:
        os.chdir(cwd)
    printed = out.getvalue()
    assert "look-in" in printed  # the plan
    assert printed.count("True holding") == 3
    page = (tmp_path / "keybox.html").read_text(encoding="utf-8")
    assert "anchorplan run: keybox" in page and "<svg" in page
    assert namespace["searches"]  # the table is out of the first view on seed 5
