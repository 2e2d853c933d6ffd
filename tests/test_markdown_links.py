"""Every relative link in the repository's markdown resolves, ``#anchors`` included.

A link is checked the way GitHub renders it: the path relative to the page that
links, and an anchor against the slugs of the target page's headings (and its
explicit ``<a id=...>`` anchors). Links in code (fenced blocks, inline spans) are
not links; links with a scheme (``https:``, ``mailto:``) are not checked.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Folders that hold no page of the repository (tools, builds, caches).
SKIPPED = {"node_modules", "build", "dist", "artifacts", "__pycache__"}

FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.M | re.S)
INLINE_CODE = re.compile(r"(`+)(?!`).+?(?<!`)\1", re.S)
LINK = re.compile(
    r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)"
)
REFERENCE = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+\"[^\"]*\")?\s*$", re.M)
HEADING = re.compile(r"^#{1,6}[ \t]+(.+?)[ \t]*#*[ \t]*$", re.M)
HTML_ANCHOR = re.compile(r"<a\s+(?:[^>]*\s)?(?:id|name)=\"([^\"]+)\"", re.I)
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def markdown_files() -> list[Path]:
    """Return the repository's ``.md`` files, hidden and build folders left out."""
    found = []
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = sorted(
            d
            for d in dirs
            if not d.startswith(".")
            and d not in SKIPPED
            and not d.endswith(".egg-info")
        )
        found += [Path(folder) / f for f in sorted(files) if f.endswith(".md")]
    return found


def prose(text: str) -> str:
    """Return ``text`` without its code: fenced blocks and inline code spans."""
    return INLINE_CODE.sub("", FENCE.sub("", text))


def slug(heading: str) -> str:
    """Return GitHub's anchor of a heading's text (before duplicates are numbered).

    >>> slug("`--mode accuracy` (seed 000, Sec. II-C)")
    '--mode-accuracy-seed-000-sec-ii-c'
    >>> slug("Traffic: the car under the bridge (seed 001, Section 4.2)")
    'traffic-the-car-under-the-bridge-seed-001-section-42'
    """
    text = re.sub(r"<[^>]+>", "", heading)  # HTML tags
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link's text only
    text = re.sub(r"[^\w\- ]", "", text.strip().lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    """Return every anchor of ``page``: its headings' slugs, numbered as GitHub does."""
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    seen: dict[str, int] = {}
    out = set(HTML_ANCHOR.findall(text))
    for heading in HEADING.findall(text):
        base = slug(heading)
        count = seen.get(base, 0)
        seen[base] = count + 1
        out.add(base if count == 0 else f"{base}-{count}")
    return out


def broken_links(page: Path, root: Path = ROOT) -> list[str]:
    """Return the links of ``page`` whose file or anchor does not exist in ``root``."""
    text = prose(page.read_text(encoding="utf-8"))
    broken = []
    for target in LINK.findall(text) + REFERENCE.findall(text):
        if not target or SCHEME.match(target):
            continue
        path, _, anchor = unquote(target).partition("#")
        resolved = (page.parent / path).resolve() if path else page
        if not resolved.exists():
            broken.append(f"{target}: no such file")
        elif anchor and (resolved.suffix != ".md" or anchor not in anchors(resolved)):
            broken.append(f"{target}: no heading #{anchor} in {resolved.name}")
        elif root not in (resolved, *resolved.parents):
            broken.append(f"{target}: outside the repository")
    return broken


PAGES = markdown_files()


def test_the_pages_are_found() -> None:
    names = {p.relative_to(ROOT).as_posix() for p in PAGES}
    assert {"README.md", "executor/README.md", "docs/benchmarks.md"} <= names


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page: Path) -> None:
    assert broken_links(page) == []


def test_a_broken_link_and_a_missing_anchor_are_found(tmp_path: Path) -> None:
    (tmp_path / "other.md").write_text("# Other page\n\n## A part (of it)\n")
    page = tmp_path / "page.md"
    page.write_text(
        "# Page\n\n[ok](other.md#a-part-of-it) [ok](#page) `[code](gone.md)`\n"
        "[gone](gone.md) [no anchor](other.md#nothing) [self](#nowhere)\n"
        "```\n[in a block](gone.md)\n```\n"
    )
    assert broken_links(page, tmp_path) == [
        "gone.md: no such file",
        "other.md#nothing: no heading #nothing in other.md",
        "#nowhere: no heading #nowhere in page.md",
    ]
