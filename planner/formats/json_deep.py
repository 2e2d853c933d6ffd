"""JSON text without recursion, for documents nested as deep as a plan is long.

Python's ``json`` encoder and decoder recurse once per nesting level, so a plan of more than
about a thousand steps (each node nests its successor) raises ``RecursionError``. These two
functions walk with explicit stacks instead; :func:`dumps` writes what ``json.dumps`` writes
(with ``indent`` or without), and :func:`loads` reads standard JSON, raising
``json.JSONDecodeError`` with the line and column of the first defect.

>>> dumps({"a": [1, None, "x"], "b": {}})
'{"a": [1, null, "x"], "b": {}}'
>>> loads('{"a": [1, null, "x"], "b": {}}')
{'a': [1, None, 'x'], 'b': {}}
"""

from __future__ import annotations

import json
import re
from json.decoder import scanstring  # type: ignore[attr-defined]
from typing import Any

_WHITESPACE = re.compile(r"[ \t\n\r]*")
_NUMBER = re.compile(r"-?(?:0|[1-9]\d*)(\.\d+)?([eE][-+]?\d+)?")
_LITERALS = {"true": True, "false": False, "null": None}


class _Text(str):
    """Literal output text on the encoder's stack (as opposed to a value to encode)."""


def dumps(value: Any, indent: int | None = None, max_levels: int | None = None) -> str:
    """Return ``value`` as JSON text, as ``json.dumps(value, indent=indent)`` would.

    With ``max_levels``, what nests deeper than that many levels is written on one line
    (as without ``indent``), so the text of a value thousands of levels deep grows with
    its size, not with its size times its depth.

    Args:
        value: dicts (string keys), lists, tuples, strings, numbers, booleans and ``None``.
        indent: spaces per level, or ``None`` for one line.
        max_levels: the deepest level indented (``None``: every level).

    >>> print(dumps({"a": {"b": [1, 2]}}, indent=1, max_levels=1))
    {
     "a": {"b": [1, 2]}
    }
    """

    def flat(level: int) -> bool:
        return indent is None or max_levels is not None and level > max_levels

    def lead(level: int, first: bool) -> str:
        """Return what comes before an item at ``level``: a comma, then a new line."""
        if flat(level):
            return "" if first else ", "
        return ("" if first else ",") + "\n" + " " * (indent or 0) * level

    def close(level: int) -> str:
        """Return what comes before the end of a container whose items are at ``level``."""
        return "" if flat(level) else "\n" + " " * (indent or 0) * (level - 1)

    out: list[str] = []
    stack: list[tuple[Any, int]] = [(value, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, _Text):
            out.append(item)
            continue
        if isinstance(item, dict):
            if not item:
                out.append("{}")
                continue
            out.append("{")
            pieces: list[tuple[Any, int]] = []
            for i, (key, child) in enumerate(item.items()):
                text = lead(level + 1, i == 0) + json.dumps(str(key)) + ": "
                pieces.append((_Text(text), level + 1))
                pieces.append((child, level + 1))
            pieces.append((_Text(close(level + 1) + "}"), level))
            stack.extend(reversed(pieces))
        elif isinstance(item, (list, tuple)):
            if not item:
                out.append("[]")
                continue
            out.append("[")
            pieces = []
            for i, child in enumerate(item):
                pieces.append((_Text(lead(level + 1, i == 0)), 0))
                pieces.append((child, level + 1))
            pieces.append((_Text(close(level + 1) + "]"), level))
            stack.extend(reversed(pieces))
        else:
            out.append(json.dumps(item))
    return "".join(out)


def loads(text: str) -> Any:
    """Parse JSON ``text`` into dicts, lists, strings, numbers, booleans and ``None``.

    Raises:
        json.JSONDecodeError: at the first defect (its ``lineno`` and ``colno`` say where).
    """
    containers: list[dict[str, Any] | list[Any]] = []
    keys: list[str | None] = []
    pos = _skip(text, 0)
    while True:
        value, pos, opened = _value(text, pos)
        if opened is not None:
            containers.append(opened)
            if isinstance(opened, dict):
                key, pos = _key(text, pos)
                keys.append(key)
            else:
                keys.append(None)
            continue
        while True:  # put the value in its container; close the containers it ends
            if not containers:
                pos = _skip(text, pos)
                if pos != len(text):
                    raise json.JSONDecodeError("Extra data", text, pos)
                return value
            top = containers[-1]
            if isinstance(top, dict):
                top[keys[-1]] = value  # type: ignore[index]
            else:
                top.append(value)
            pos = _skip(text, pos)
            char = text[pos : pos + 1]
            if char == ",":
                pos = _skip(text, pos + 1)
                if isinstance(top, dict):
                    keys[-1], pos = _key(text, pos)
                break
            if char == ("}" if isinstance(top, dict) else "]"):
                value = containers.pop()
                keys.pop()
                pos += 1
                continue
            expected = "',' or '}'" if isinstance(top, dict) else "',' or ']'"
            raise json.JSONDecodeError(f"Expecting {expected}", text, pos)


def _skip(text: str, pos: int) -> int:
    match = _WHITESPACE.match(text, pos)
    return match.end() if match else pos


def _key(text: str, pos: int) -> tuple[str, int]:
    """Read ``"key":`` at ``pos``; return the key and the position of its value."""
    if text[pos : pos + 1] != '"':
        raise json.JSONDecodeError(
            "Expecting property name enclosed in double quotes", text, pos
        )
    key, pos = scanstring(text, pos + 1)
    pos = _skip(text, pos)
    if text[pos : pos + 1] != ":":
        raise json.JSONDecodeError("Expecting ':' delimiter", text, pos)
    return key, _skip(text, pos + 1)


def _value(text: str, pos: int) -> tuple[Any, int, dict[str, Any] | list[Any] | None]:
    """Read a scalar or an empty container at ``pos``, or open a non-empty one.

    Returns:
        ``(value, next position, None)``, or ``(None, position inside, new container)``.
    """
    char = text[pos : pos + 1]
    if char in ("{", "["):
        inside = _skip(text, pos + 1)
        closer = "}" if char == "{" else "]"
        empty: dict[str, Any] | list[Any] = {} if char == "{" else []
        if text[inside : inside + 1] == closer:
            return empty, inside + 1, None
        return None, inside, empty
    if char == '"':
        value, end = scanstring(text, pos + 1)
        return value, end, None
    for word, literal in _LITERALS.items():
        if text.startswith(word, pos):
            return literal, pos + len(word), None
    match = _NUMBER.match(text, pos)
    if match:
        number = match.group()
        if match.group(1) or match.group(2):
            return float(number), match.end(), None
        return int(number), match.end(), None
    raise json.JSONDecodeError("Expecting value", text, pos)
