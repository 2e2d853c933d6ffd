"""The camera images of a run, kept for a report or a recording, and their boxes.

A :class:`FrameStore` is the world's frame sink (``worlds.capture``): it keeps
every image a run took, only when a report or a recording asked for them. The
boxes drawn on an image are the percepts' own (the segmented regions the
perception produced), labelled from the trace's anchoring records: the symbol a
percept was anchored to and its match degree, or "unanchored".
"""

from __future__ import annotations

import base64
import io
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from html import escape
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import worlds

#: Anchoring operations that rest an anchor on a percept of the current image
#: (``hand``: a skill's hand-camera percept, e.g. the book it grasped).
GROUNDING_OPERATIONS = ("found", "tracked", "reacquired", "disambiguated", "hand")


class FrameStore:
    """Collects the images a world renders, in order (a ``worlds.FrameSink``).

    Args:
        limit: Keep at most this many images (the first ones); None keeps all.
    """

    def __init__(self, limit: int | None = None) -> None:
        if limit is not None and limit < 0:
            raise ValueError(f"limit must be >= 0, got {limit}")
        self.limit = limit
        self.frames: list[worlds.CapturedFrame] = []
        self.dropped = 0

    def __call__(self, frame: worlds.CapturedFrame) -> None:
        """Keep one image (counted as dropped past the limit)."""
        if self.limit is not None and len(self.frames) >= self.limit:
            self.dropped += 1
            return
        self.frames.append(frame)

    def of_sensor(self, sensor: str) -> list[worlds.CapturedFrame]:
        """Return the images of one sensor, in order."""
        return [f for f in self.frames if f.sensor == sensor]


@dataclass(frozen=True, slots=True)
class Box:
    """One percept's region on an image, with what the run made of it.

    Attributes:
        bbox: ``(u_min, v_min, u_max, v_max)`` in pixels.
        percept: The percept's id (``camera:17``).
        symbol: The symbol anchored to it, or None (unanchored).
        match: The match degree interval ``(necessity, possibility)``, or None.
        note: Further words (e.g. the symbol whose Track vetoed it).
    """

    bbox: tuple[int, int, int, int]
    percept: str
    symbol: str | None
    match: tuple[float, float] | None
    note: str = ""

    @property
    def label(self) -> str:
        """Return the caption drawn beside the box.

        >>> Box((0, 0, 1, 1), "camera:1", "cup", (0.5, 1.0)).label
        'cup 0.50–1.00'
        >>> Box((0, 0, 1, 1), "camera:2", None, None, "vetoed for car1").label
        'unanchored (vetoed for car1)'
        """
        name = self.symbol or "unanchored"
        if self.match is not None:
            lo, hi = self.match
            name += f" {lo:.2f}" if lo == hi else f" {lo:.2f}–{hi:.2f}"
        return f"{name} ({self.note})" if self.note else name


def percept_labels(
    records: Iterable[Mapping[str, Any]],
) -> dict[str, tuple[str, tuple[float, float] | None, str]]:
    """Return percept id -> (symbol, match, note) from the trace's anchoring records.

    The first grounding of a percept names it (a skill's hand-camera percept is
    noted so); a percept that was only vetoed stays unanchored, noted with the
    symbol that refused it.

    >>> labels = percept_labels([
    ...     {"kind": "anchoring", "operation": "found", "symbol": "b",
    ...      "percept": "camera:3", "match": [0.9, 1.0]},
    ...     {"kind": "anchoring", "operation": "vetoed", "symbol": "b",
    ...      "percept": "camera:4", "match": None}])
    >>> labels["camera:3"], labels["camera:4"]
    (('b', (0.9, 1.0), ''), ('', None, 'vetoed for b'))
    >>> percept_labels([{"kind": "anchoring", "operation": "hand", "symbol": "book1",
    ...                  "percept": "hand_camera:7", "match": None}])
    {'hand_camera:7': ('book1', None, 'hand camera')}
    """
    labels: dict[str, tuple[str, tuple[float, float] | None, str]] = {}
    for record in records:
        if record.get("kind") != "anchoring" or not record.get("percept"):
            continue
        pid, operation = str(record["percept"]), record.get("operation")
        match = record.get("match")
        degree = None if match is None else (float(match[0]), float(match[1]))
        if operation in GROUNDING_OPERATIONS:
            if pid not in labels or not labels[pid][0]:
                note = "hand camera" if operation == "hand" else ""
                labels[pid] = (str(record["symbol"]), degree, note)
        elif operation == "vetoed" and pid not in labels:
            labels[pid] = ("", None, f"vetoed for {record['symbol']}")
    return labels


def boxes(
    frame: worlds.CapturedFrame,
    labels: Mapping[str, tuple[str, tuple[float, float] | None, str]],
) -> list[Box]:
    """Return the boxes of the percepts detected in ``frame``, labelled."""
    out = []
    for percept in frame.percepts:
        if percept.bbox is None:
            continue
        pid = f"{percept.sensor}:{percept.percept_id}"
        symbol, match, note = labels.get(pid, ("", None, ""))
        out.append(Box(percept.bbox, pid, symbol or None, match, note))
    return out


def encode_jpeg(rgb: np.ndarray, quality: int = 85) -> bytes:
    r"""Return an H×W×3 uint8 image as JPEG bytes.

    >>> encode_jpeg(np.zeros((4, 4, 3), dtype=np.uint8))[:2] == b"\xff\xd8"
    True
    """
    from PIL import Image  # only when a report or recording is written

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb)).save(
        buffer, format="JPEG", quality=quality
    )
    return buffer.getvalue()


def frame_svg(
    frame: worlds.CapturedFrame, drawn: Iterable[Box], scale: float = 2.0
) -> str:
    """Return an inline SVG of the image with each box drawn and labelled.

    Args:
        frame: The image.
        drawn: The boxes to draw (anchored boxes green, unanchored orange).
        scale: Display size over pixel size.
    """
    h, w = frame.rgb.shape[:2]
    data = base64.b64encode(encode_jpeg(frame.rgb)).decode("ascii")
    parts = [
        f'<svg class="frame" xmlns="http://www.w3.org/2000/svg" '
        f'width="{w * scale:.0f}" height="{h * scale:.0f}" viewBox="0 0 {w} {h}">',
        f'<image width="{w}" height="{h}" href="data:image/jpeg;base64,{data}"/>',
    ]
    size = max(6.0, h / 30.0)
    for box in drawn:
        u0, v0, u1, v1 = box.bbox
        colour = "#2ecc40" if box.symbol else "#ff851b"
        parts.append(
            f'<rect x="{u0}" y="{v0}" width="{u1 - u0 + 1}" height="{v1 - v0 + 1}" '
            f'fill="none" stroke="{colour}" stroke-width="{size / 6:.2f}"/>'
        )
        y = v0 - 1 if v0 > size else v1 + size
        parts.append(
            f'<text x="{u0}" y="{y:.1f}" font-size="{size:.1f}" fill="{colour}" '
            f'stroke="black" stroke-width="{size / 20:.2f}" paint-order="stroke">'
            f"{escape(box.label)}</text>"
        )
    parts.append("</svg>")
    return "".join(parts)
