"""The blocks a report is made of, rendered as Markdown and as self-contained HTML.

A :data:`Block` is ``(kind, payload)``: ``("h1" | "h2" | "h3", text)``, ``("p", text)``,
``("table", (header, rows))`` (see :func:`table_block`), ``("figure", (png_path, alt_text))``
or ``("gifs", [(gif_path, caption, embed), ...])``. The Markdown links the figures and GIFs
(paths relative to the report's folder); the HTML embeds the figures and the GIFs marked
``embed`` (the rest are named, not linked: a size budget).
"""

from __future__ import annotations

import base64
import html
import os
from pathlib import Path
from typing import Any

Block = tuple[str, Any]  # ("h1".."h3" | "p" | "table" | "figure" | "gifs", payload)


def table_block(header: list[str], rows: list[list[Any]]) -> Block:
    """A table: ``header`` (its column names) and ``rows`` (one cell per column each)."""
    return ("table", (header, rows))


def markdown_page(blocks: list[Block], root: Path) -> str:
    """``blocks`` as a Markdown page whose figure and GIF links are relative to ``root``."""
    lines: list[str] = []
    for kind, payload in blocks:
        if kind in ("h1", "h2", "h3"):
            lines += ["#" * int(kind[1]) + " " + payload, ""]
        elif kind == "p":
            lines += [payload, ""]
        elif kind == "table":
            head, rows = payload
            lines.append("| " + " | ".join(head) + " |")
            lines.append("|" + "---|" * len(head))
            lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
            lines.append("")
        elif kind == "figure":
            path, alt = payload
            lines += [f"![{alt}]({os.path.relpath(path, root)})", ""]
        elif kind == "gifs":
            for path, caption, _ in payload:
                lines.append(f"- {caption}: ![{caption}]({os.path.relpath(path, root)})")
            lines.append("")
    return "\n".join(lines)


def _data_uri(path: Path, mime: str) -> str:
    """The file at ``path`` as a base64 ``data:`` URI of type ``mime``."""
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
th { background: #f2f2f2; }
img.figure { max-width: 100%; display: block; margin: 0.5em 0 1.5em; }
.gifs { display: flex; flex-wrap: wrap; gap: 1em; }
.gifs figure { margin: 0; }
.gifs figcaption { font-size: 0.8em; }
"""


def html_page(blocks: list[Block], title: str) -> str:
    """``blocks`` as one self-contained HTML page titled ``seqreward report: <title>``."""
    e = html.escape
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>seqreward report: {e(title)}</title><style>{CSS}</style></head><body>",
    ]
    for kind, payload in blocks:
        if kind in ("h1", "h2", "h3"):
            out.append(f"<{kind}>{e(payload)}</{kind}>")
        elif kind == "p":
            out.append(f"<p>{e(payload)}</p>")
        elif kind == "table":
            head, rows = payload
            out.append("<table><thead><tr>" + "".join(f"<th>{e(h)}</th>" for h in head))
            out.append("</tr></thead><tbody>")
            for row in rows:
                out.append("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in row) + "</tr>")
            out.append("</tbody></table>")
        elif kind == "figure":
            path, alt = payload
            out.append(f'<img class="figure" alt="{e(alt)}" src="{_data_uri(path, "image/png")}">')
        elif kind == "gifs":
            out.append('<div class="gifs">')
            for path, caption, embed in payload:
                if embed:
                    src = _data_uri(path, "image/gif")
                    out.append(
                        f'<figure><img alt="{e(caption)}" src="{src}">'
                        f"<figcaption>{e(caption)}</figcaption></figure>"
                    )
                else:
                    out.append(f"<p>{e(caption)}: {e(str(path))} (not embedded: size budget)</p>")
            out.append("</div>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
