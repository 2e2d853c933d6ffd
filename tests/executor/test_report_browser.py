"""The HTML report in a real browser: headless Chromium loads it from disk.

The page must raise no console error or exception, the plan's SVG and at least
one camera frame must be laid out visibly, and the screenshot is kept as a test
artifact in ``artifacts/`` (git-ignored). Skipped only when Chromium is absent
(``.ci/run`` installs Debian's ``chromium`` when it is missing).
"""

import io
import json
from pathlib import Path

import pytest
from PIL import Image

from executor.cli import main
from tests.executor.chromium import Chromium, find_chromium

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "artifacts"

CHECK = """JSON.stringify((() => {
  const shown = (e) => {
    const box = e.getBoundingClientRect(), style = getComputedStyle(e);
    return box.width > 0 && box.height > 0 && style.display !== "none"
      && style.visibility !== "hidden";
  };
  const frames = [...document.querySelectorAll("svg.frame")];
  return {
    plans: [...document.querySelectorAll("svg.plan")].map(shown),
    frames: frames.filter(shown).length,
    images: frames.filter((f) => f.querySelector("image")).length,
    boxes: document.querySelectorAll("svg.frame rect").length,
    taken: document.querySelectorAll("svg.plan g.taken").length,
  };
})())"""

chromium = find_chromium()
pytestmark = pytest.mark.skipif(chromium is None, reason="no Chromium installed")


def test_the_report_loads_cleanly_in_headless_chromium(tmp_path, capsys) -> None:
    page = tmp_path / "suitcase.html"
    assert main(["run", "suitcase", "--report", str(page)]) == 0
    capsys.readouterr()
    assert chromium is not None
    with Chromium(chromium) as browser:
        loaded = browser.load(page.as_uri(), CHECK)
    assert loaded.errors == []
    check = json.loads(loaded.check)
    assert check["plans"] and all(check["plans"])
    assert check["frames"] >= 1 and check["images"] == check["frames"]
    assert check["boxes"] >= 1 and check["taken"] >= 3
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "report-suitcase.png"
    shot.write_bytes(loaded.screenshot)
    (tmp_path / "report-suitcase.png").write_bytes(loaded.screenshot)
    image = Image.open(io.BytesIO(loaded.screenshot)).convert("L")
    low, high = image.getextrema()
    assert image.size == (1280, 1800) and high - low > 100  # drawn, not blank
