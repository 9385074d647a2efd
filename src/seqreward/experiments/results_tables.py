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
import io
import json
import re
from collections.abc import Callable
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


def humanoid_runs_rows(root: str | Path) -> list[dict[str, str]]:
    """One row per single-run record, ``docs/humanoid_runs/<task>_<reward>_<algo>-seed<k>``
    ``.summary.json``.

    ``<reward>`` may carry ``-visual`` (visual distance) and ``-confidence`` (rewards scaled by
    the encoder's confidence); ``<algo>`` is ``sac`` or ``crossq<critic width>``.
    """
    rows = []
    for path in sorted((Path(root) / "docs" / "humanoid_runs").glob("*.summary.json")):
        task, reward, algo_seed = path.name.removesuffix(".summary.json").split("_")
        algo = algo_seed.split("-seed")[0]
        if algo.startswith("crossq"):
            algo = f"CrossQ (critic {algo.removeprefix('crossq')})"
        else:
            algo = algo.upper()
        s = json.loads(path.read_text())
        floor = s.get("still_standing_floor")
        rows.append(
            {
                "task": task,
                "reward": reward,
                "algo": algo,
                "steps": f"{round(s['steps'] / 1000)}k",
                "final success": f"{s['final_success']:.2f}",
                "best success": f"{s['best_success']:.2f}",
                "floor": "-" if floor is None else f"{floor:.1f}",
                "final torso height": f"{s['final_torso_height']:.2f}",
                "env steps/s": f"{s['steps_per_second']:.0f}",
            }
        )
    return rows


#: CSVs derived from committed records (path relative to the repository root -> rows builder).
DERIVED: dict[str, Callable[[Path], list[dict[str, str]]]] = {
    "docs/humanoid_runs/runs.csv": humanoid_runs_rows,
}


def csv_text(rows: list[dict[str, str]]) -> str:
    """The CSV file :func:`seqreward.io.write_csv` writes for ``rows``."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\r\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def stale_derived(root: str | Path) -> list[str]:
    """Derived CSVs (:data:`DERIVED`) that differ from what their records give today."""
    root = Path(root)
    stale = []
    for name, build in DERIVED.items():
        path = root / name
        if not path.is_file() or path.read_bytes().decode() != csv_text(build(root)):
            stale.append(name)
    return stale


__all__ = [
    "DERIVED",
    "csv_text",
    "humanoid_runs_rows",
    "markdown_table",
    "render_tables",
    "stale_derived",
    "stale_tables",
]
