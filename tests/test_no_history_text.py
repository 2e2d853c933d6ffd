"""The shipped tree describes the product as it is: no cited issues, no before/after.

History lives in git (the commit messages). This test walks the shipped tree: the
four packages, ``tests/``, ``README.md``, ``docs/`` and ``pyproject.toml``, every
text file in them (docs, ``--help`` texts, comments, docstrings, test names). It
fails on a cited issue (its number, or a reference to "the" issue) and on the patterns of
a before/after account ("was 3, now 5", "(was 3)", "before and after (abc1234 ->
def5678)", "is now", "as before", "once missed", "Fixed: ..."). Write what the
product does now, and the reason where there is one.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: What is shipped: the packages, their tests and the documents.
SHIPPED = ("planner", "anchoring", "worlds", "executor", "tests", "docs")
SHIPPED_FILES = ("README.md", "pyproject.toml")

#: The text files among them (images and other binaries are not read).
TEXT_SUFFIXES = {".py", ".md", ".toml", ".pddl", ".txt", ".json", ".cfg", ".ini"}

#: This file spells the patterns out to find them, so it is not scanned.
SELF = Path(__file__).resolve()

#: Name -> pattern (case-insensitive) of a phrase that tells history, not the product.
PATTERNS: dict[str, str] = {
    "a cited issue": r"\bissues?\s*#?\s*\d+|\b(?:the|this|that)\s+issue\b|\bissue's\b",
    "before and after": r"\bbefore\s*(?:and|/|&)\s*after\b",
    "a commit range": (
        r"\b[0-9a-f]{7,40}\s*(?:->|→|\.\.)\s*[0-9a-f]{7,40}\b"
        r"|\bcommit\s*(?:->|→)\s*commit\b"
    ),
    "(was ...)": r"\(was\b",
    "was X, now Y": r"\bwas\b(?:[^.;:\n]|\.(?=\d)){0,60}?,\s*now\b",
    "is now": r"\b(?:is|are)\s+now\b",
    "now does": r"\bnow\s+(?:[a-z]+s|does|is|has)\b",
    "as before": r"\bas before\b",
    "used to": r"\bused to\b",
    "once did": r"\bonce\s+(?:was|were|gave|took|missed|failed|grasped|read|had)\b",
    "fixed": r"(?-i:\bFixed:)",
    "previously": r"\b(?:previously|formerly)\b",
    "today's": r"\btoday(?:'s)?\b",
    "a session's account": (
        r"\b(?:a|another|this|one|the lead's)\s+(?:session|helper)\s+"
        r"(?:found|made|measured|saw|ran|noticed|showed|wrote|rewrote|added|fixed|split)\b"
    ),
    "recent changes": r"\brecent(?:ly)?\s+(?:split|splits|changes?|commits?|sessions?)\b",
    "found so far": r"\b(?:false successes|bugs|failures)\s+found so far\b",
}

#: Phrases that match a pattern but are the product's own language, and why.
ALLOWED: dict[str, str] = {
    "used to pick": "passive 'used for': the context a grounding is picked by",
    "used to place": "passive 'used for': the true poses that place the nose",
    "used to track": "passive 'used for': an image the resolver does not track with",
    "used to index": "passive 'used for': an index into the list of anchors",
}

COMPILED = {name: re.compile(p, re.IGNORECASE) for name, p in PATTERNS.items()}
ALLOWED_RE = re.compile("|".join(map(re.escape, ALLOWED)), re.IGNORECASE)


def shipped_files(root: Path = ROOT) -> list[Path]:
    """Return the text files of the shipped tree under ``root``, this one left out."""
    found = [root / name for name in SHIPPED_FILES if (root / name).is_file()]
    for top in SHIPPED:
        for folder, dirs, files in os.walk(root / top):
            dirs[:] = sorted(
                d
                for d in dirs
                if not d.startswith(".")
                and d != "__pycache__"
                and not d.endswith(".egg-info")
            )
            found += [
                Path(folder) / f
                for f in sorted(files)
                if Path(f).suffix in TEXT_SUFFIXES
            ]
    return [p for p in found if p.resolve() != SELF]


def history_phrases(text: str) -> list[tuple[int, str, str]]:
    """Return ``(line, pattern name, line text)`` for every history phrase in ``text``.

    >>> [(n, name) for n, name, _ in history_phrases("Find.\\nIt now checks (was 2).")]
    [(2, '(was ...)'), (2, 'now does')]
    >>> history_phrases("The context used to pick a grounding.")
    []
    """
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        kept = ALLOWED_RE.sub(" ", line)
        for name, pattern in COMPILED.items():
            if pattern.search(kept):
                found.append((number, name, line.strip()))
    return found


def test_the_shipped_tree_is_found() -> None:
    names = {p.relative_to(ROOT).as_posix() for p in shipped_files()}
    assert {"README.md", "pyproject.toml", "executor/README.md"} <= names
    assert "tests/test_no_history_text.py" not in names


def test_no_history_text_in_the_shipped_tree() -> None:
    found = [
        f"{path.relative_to(ROOT)}:{line}: {name}: {text}"
        for path in shipped_files()
        for line, name, text in history_phrases(path.read_text(encoding="utf-8"))
    ]
    assert found == [], "describe the product as it is:\n" + "\n".join(found)


@pytest.mark.parametrize(
    "text, name",
    [
        ("the sweep of issue 13", "a cited issue"),
        ("see issue #7", "a cited issue"),
        ("Against the issue's targets", "a cited issue"),
        ("before and after (abc1234 -> def5678)", "before and after"),
        ("measured at abc1234 → def5678", "a commit range"),
        ("three readings (was 2)", "(was ...)"),
        ("the margin was 0.5, now 0.3", "was X, now Y"),
        ("A reacquisition is now confirmed", "is now"),
        ("the suitcase run now checks that label", "now does"),
        ("taken at once, as before", "as before"),
        ("traffic used to ignore the rate", "used to"),
        ("two seeds it once missed", "once did"),
        ("(Fixed: seeds 3 and 16)", "fixed"),
        ("what today's executor relies on", "today's"),
        ("a session found 47 places", "a session's account"),
        ("the recent splits", "recent changes"),
        ("the false successes found so far", "found so far"),
    ],
)
def test_each_pattern_finds_its_phrase(text: str, name: str) -> None:
    assert name in {n for _, n, _ in history_phrases(text)}


def test_allowed_phrases_are_product_language() -> None:
    for phrase in ALLOWED:
        assert history_phrases(f"The value {phrase} it.") == []
