"""The self-contained HTML report of a run: plan, images, anchors, figures, summary.

Everything is inlined (SVG drawings, JPEG images as data URIs, the style sheet),
so the file opens from disk with no network and no server, and it has no
script. It is built from the trace records and the images the run took
(:class:`~executor.report.frames.FrameStore`); a run that failed or was
interrupted gets the same report of what happened up to then.
"""

from __future__ import annotations

import platform
from collections.abc import Mapping, Sequence
from html import escape
from importlib import metadata
from typing import Any

import worlds
from executor.report.figures import FigureFunction
from executor.report.frames import boxes, frame_svg, percept_labels
from executor.report.plan_svg import (
    DisplayNode,
    PlanTextError,
    mark_taken,
    parse_plan,
    plan_svg,
)
from executor.report.timeline import timeline_svg

STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; max-width: 1400px; }
h1 { font-size: 1.5em; } h2 { border-bottom: 1px solid #ccc; margin-top: 1.6em; }
table.summary td, table.summary th { padding: 2px 10px; text-align: left; }
.status-ok { color: #2e7d32; font-weight: bold; }
.status-failed, .status-interrupted { color: #c62828; font-weight: bold; }
.scroll { overflow: auto; max-height: 640px; border: 1px solid #eee; padding: 4px; }
.frames { display: flex; flex-wrap: wrap; gap: 10px; }
.strip { display: flex; gap: 6px; overflow-x: auto; }
svg.frame { border: 1px solid #999; }
figure { margin: 0; } figcaption { font-size: 0.8em; color: #555; }
table.steps { border-collapse: collapse; font-size: 0.85em; }
table.steps td { border-top: 1px solid #eee; padding: 2px 8px; }
tr.failed td { background: #ffebee; }
"""

#: Head-camera images drawn in full; past this the rest are counted, not drawn.
MAX_HEAD_FRAMES = 400
MAX_HAND_FRAMES = 400
#: Up to this many images of a camera are drawn at full scale.
FEW_FRAMES = 12


def versions() -> dict[str, str]:
    """Return the versions that made the run (package, Python, simulator)."""
    out = {"python": platform.python_version()}
    for package in ("anchorplan", "pybullet", "numpy", "unified-planning"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = "not installed"
    return out


def _goal_atom(atom: Mapping[str, Any]) -> str:
    """Return one goal atom as the run knows it: sensed, or only believed.

    >>> _goal_atom({"atom": "near c", "status": "assumed", "source": "effect",
    ...             "holds": True})
    'near c: assumed (effect), believed to hold'
    """
    if atom["status"] == "sensed":
        verdict = "holds" if atom["holds"] else "does not hold"
    else:
        verdict = "believed to hold" if atom["holds"] else "believed not to hold"
    return f"{atom['atom']}: {atom['status']} ({atom['source']}), {verdict}"


def _summary(summary: Mapping[str, Any], status: str, records: Sequence) -> str:
    observed = [
        f"{atom} = {str(value).lower()}"
        for r in records
        if r.get("kind") == "branch"
        for atom, value in r["observed"].items()
    ]
    rows = [("status", f'<span class="status-{status}">{escape(status)}</span>')]
    for key, value in summary.items():
        if key == "goal" and isinstance(value, list):  # each goal atom, how known
            value = "; ".join(_goal_atom(a) for a in value)
        elif isinstance(value, Mapping):
            value = ", ".join(f"{k} {v}" for k, v in value.items())
        elif isinstance(value, list) and len(value) > 4:
            value = f"{len(value)} values (per book or frame: see the figures)"
        rows.append((key, escape(str(value))))
    rows.append(("observed atoms", escape(", ".join(observed) or "none")))
    rows.append(
        ("versions", escape(", ".join(f"{k} {v}" for k, v in versions().items())))
    )
    body = "".join(f"<tr><th>{escape(k)}</th><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="summary">{body}</table>'


def _plans(records: Sequence[Mapping[str, Any]]) -> str:
    plans = [r for r in records if r.get("kind") == "plan"]
    trees: list[DisplayNode | None] = []
    for r in plans:
        try:
            trees.append(parse_plan(str(r["plan"])))
        except PlanTextError:
            trees.append(None)
    mark_taken([t for t in trees if t is not None], records)
    parts = []
    for r, tree in zip(plans, trees, strict=True):
        title = f"plan ({r.get('purpose', '')}) at t={r['time']:.2f} s"
        drawing = (
            plan_svg(tree, title)
            if tree is not None
            else f"<pre>{escape(str(r['plan']))}</pre>"
        )
        parts.append(f'<h3>{escape(title)}</h3><div class="scroll">{drawing}</div>')
    return "".join(parts) or '<p class="empty">No plan was made.</p>'


def _steps(records: Sequence[Mapping[str, Any]]) -> str:
    rows = []
    for r in records:
        kind = r.get("kind")
        if kind == "skill":
            ok = bool(r.get("success"))
            rows.append(
                f'<tr class="{"ok" if ok else "failed"}"><td>{r["time"]:.2f}</td>'
                f"<td>{escape(str(r['action']))}</td><td>{'✓' if ok else '✗'}</td>"
                f"<td>{escape(str(r.get('message', '')))}</td></tr>"
            )
        elif kind in ("replan", "outcome") or (
            kind == "acquisition" and r.get("failed")
        ):
            text = {
                "replan": f"replan: {r.get('reason', '')}",
                "outcome": "goal reached"
                if r.get("success")
                else f"FAILED: {r.get('reason', '')}",
                "acquisition": f"{r.get('category')}: acquisition failed, repeated",
            }[kind]
            cls = "failed" if kind != "outcome" or not r.get("success") else "ok"
            rows.append(
                f'<tr class="{cls}"><td>{r["time"]:.2f}</td>'
                f'<td colspan="3">{escape(text)}</td></tr>'
            )
    if not rows:
        return '<p class="empty">No step was carried out.</p>'
    return f'<table class="steps">{"".join(rows)}</table>'


def _frames(
    frames: Sequence[worlds.CapturedFrame],
    records: Sequence[Mapping[str, Any]],
    sensor: str,
    scale: float,
    limit: int,
) -> str:
    chosen = [f for f in frames if f.sensor == sensor]
    if not chosen:
        return f'<p class="empty">No {sensor.replace("_", " ")} image was taken.</p>'
    labels = percept_labels(records)
    if len(chosen) > FEW_FRAMES:
        scale /= 2.0  # many images (traffic follows a car every frame): smaller
    figures = []
    for frame in chosen[:limit]:
        drawn = boxes(frame, labels)
        caption = (
            f"t={frame.time:.2f} s, {frame.category}: {len(frame.percepts)} percepts"
        )
        figures.append(
            f"<figure>{frame_svg(frame, drawn, scale)}"
            f"<figcaption>{escape(caption)}</figcaption></figure>"
        )
    more = len(chosen) - limit
    tail = f"<p>{more} more images not drawn.</p>" if more > 0 else ""
    cls = "frames" if sensor == "camera" else "strip"
    return f'<div class="{cls}">{"".join(figures)}</div>{tail}'


def build_html(
    records: Sequence[Mapping[str, Any]],
    frames: Sequence[worlds.CapturedFrame],
    summary: Mapping[str, Any],
    *,
    scenario: str,
    status: str,
    figures: FigureFunction | None = None,
) -> str:
    """Return the report page.

    Args:
        records: The trace records, in order.
        frames: The images the run took, in order.
        summary: The run's summary (its ``--json`` object, or what is known of
            an unfinished run).
        scenario: The scenario's name (the page's title).
        status: ``ok``, ``failed`` or ``interrupted``.
        figures: The scenario's figures (``Scenario.figures``), or None.
    """
    drawn = [] if figures is None else figures(records, frames)
    figure_html = "".join(
        f"<figure>{svg}<figcaption>{escape(caption)}</figcaption></figure>"
        for caption, svg in drawn
    )
    title = f"anchorplan run: {scenario}"
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>"
        f"<h1>{escape(title)}</h1>"
        f'<section id="summary"><h2>Summary</h2>'
        f"{_summary(summary, status, records)}</section>"
        f'<section id="plan"><h2>Plan</h2>{_plans(records)}</section>'
        f'<section id="steps"><h2>Steps</h2>{_steps(records)}</section>'
        f'<section id="head"><h2>Head camera</h2>'
        f"{_frames(frames, records, 'camera', 1.5, MAX_HEAD_FRAMES)}</section>"
        f'<section id="hand"><h2>Hand camera</h2>'
        f"{_frames(frames, records, 'hand_camera', 1.5, MAX_HAND_FRAMES)}</section>"
        f'<section id="anchors"><h2>Anchors</h2>{timeline_svg(records)}</section>'
        + (
            f'<section id="figures"><h2>Scenario figures</h2>{figure_html}</section>'
            if figure_html
            else ""
        )
        + "</body></html>"
    )
