"""README results tables generated from the CSV files they summarise, never typed by hand.

A table in a Markdown file sits between two marker lines::

    <!-- results-table: docs/sweep-nav/aggregate.csv -->
    | method | demo | ... |
    <!-- /results-table -->

and :func:`render_tables` rewrites what lies between them from the CSV (path relative to the
repository root): one column per CSV column, in order, values exactly as the CSV spells them
(whoever writes the CSV chooses the precision). An optional ``columns=a,b,c`` after the path keeps
those columns in that order. ``scripts/render-results.py`` applies it to the README;
``--check`` (and a test) fails when a table and its CSV disagree.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

MARKER = re.compile(
    r"^<!-- results-table: (?P<path>\S+)(?: columns=(?P<columns>\S+))? -->\n"
    r"(?P<body>.*?)"
    r"^<!-- /results-table -->$",
    re.MULTILINE | re.DOTALL,
)


def markdown_table(path: str | Path, columns: list[str] | None = None) -> str:
    """The Markdown table of a CSV file (header row from the CSV's header)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"results table source {path} does not exist; regenerate it.")
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        names = list(reader.fieldnames or [])
        rows = list(reader)
    if columns:
        missing = [c for c in columns if c not in names]
        if missing:
            raise ValueError(f"{path} has no column(s) {missing}; its columns are {names}.")
        names = columns

    def cell(value: str | None) -> str:
        return (value or "").replace("|", "\\|")

    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    lines += ["| " + " | ".join(cell(row[n]) for n in names) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def render_tables(text: str, root: str | Path) -> str:
    """``text`` with every marked table regenerated from its CSV under ``root``."""
    root = Path(root)

    def replace(match: re.Match) -> str:
        columns = match["columns"].split(",") if match["columns"] else None
        header = match.group(0).splitlines()[0]
        table = markdown_table(root / match["path"], columns)
        return f"{header}\n{table}<!-- /results-table -->"

    return MARKER.sub(replace, text)


def stale_tables(text: str, root: str | Path) -> list[str]:
    """CSV paths of the marked tables in ``text`` that differ from their CSV."""
    root = Path(root)
    stale = []
    for match in MARKER.finditer(text):
        columns = match["columns"].split(",") if match["columns"] else None
        if match["body"] != markdown_table(root / match["path"], columns):
            stale.append(match["path"])
    return stale


__all__ = ["markdown_table", "render_tables", "stale_tables"]
