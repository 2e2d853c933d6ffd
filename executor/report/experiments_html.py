"""The experiment report as one self-contained HTML page beside its markdown.

The markdown of ``anchorplan experiment report`` is rendered as HTML (its tables
included), and each experiment whose result draws figures (an optional
``figures() -> [(caption, svg)]`` method) gets them inlined under its section.
No script, no network: the page opens from disk.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from typing import Any

STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; max-width: 1200px; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; }
th { background: #f5f5f5; } code { background: #f5f5f5; padding: 0 3px; }
figure { margin: 0.5em 0; } figcaption { font-size: 0.85em; color: #555; }
"""


def markdown_html(text: str) -> str:
    r"""Return the HTML of a markdown text (CommonMark with tables).

    >>> markdown_html("| a |\n|---|\n| 1 |").count("<td>")
    1
    """
    from markdown_it import MarkdownIt

    return str(MarkdownIt("commonmark", {"html": False}).enable("table").render(text))


def experiments_html(
    markdown: str, results: Sequence[tuple[str, Any]], title: str = "Experiments"
) -> str:
    """Return the page: the rendered markdown, then each experiment's figures.

    Args:
        markdown: The report's markdown.
        results: ``(name, result)`` pairs; a result may offer ``figures()``.
        title: The page's title.
    """
    figures = []
    for name, result in results:
        draw = getattr(result, "figures", None)
        if draw is None:
            continue
        for caption, svg in draw():
            figures.append(
                f'<figure id="figure-{escape(name)}">{svg}'
                f"<figcaption>{escape(caption)}</figcaption></figure>"
            )
    plots = (
        '<section id="figures"><h2>Figures</h2>' + "".join(figures) + "</section>"
        if figures
        else ""
    )
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>{escape(title)}</title><style>{STYLE}</style></head><body>"
        f"{markdown_html(markdown)}{plots}</body></html>"
    )
