"""README results tables generated from the CSV files they summarise, never typed by hand.

A table in a Markdown file sits between two marker lines::

    <!-- results-table: docs/nav/figure6.csv -->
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


def _read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def nav_ten_seed_rows(root: str | Path) -> list[dict[str, str]]:
    """Figure 6 over seeds from ``results/nav`` (its runs and ``seqreward report`` CSVs).

    Per method: each demo's mean final ordered success with its 95% bootstrap CI over seeds and
    how many seeds end at 1.0, then the IQM over demos x seeds with rliable's CI and the
    probability that SDTW+ beats the method.
    """
    sweep = Path(root) / "results" / "nav"
    if not (sweep / "per_task.csv").is_file():
        return []  # not reported yet: nothing to derive
    per_task = [r for r in _read_csv(sweep / "per_task.csv") if r["score"] == "final_success"]
    aggregate = {
        r["method"]: r for r in _read_csv(sweep / "aggregate.csv") if r["score"] == "final_success"
    }
    demos = list(dict.fromkeys(r["task"] for r in per_task))
    methods = list(dict.fromkeys(r["method"] for r in per_task))

    def interval(value: str, low: str, high: str) -> str:
        return f"{float(value):.2f}" + (f" [{float(low):.2f}, {float(high):.2f}]" if low else "")

    rows = []
    for method in methods:
        row = {"method": method}
        for demo in demos:
            cell = next(r for r in per_task if r["task"] == demo and r["method"] == method)
            finals = [
                json.loads(path.read_text())["final_success"]
                for path in sorted((sweep / "runs" / demo / method).glob("seed*/summary.json"))
            ]
            row[f"{demo}: mean [95% CI]"] = interval(cell["mean"], cell["ci_low"], cell["ci_high"])
            row[f"{demo}: seeds at 1.0"] = f"{sum(f == 1.0 for f in finals)}/{len(finals)}"
        agg = aggregate[method]
        row["IQM, both demos [95% CI]"] = interval(agg["iqm"], agg["iqm_low"], agg["iqm_high"])
        p_better = agg.get("p_sdtw+_better", "")
        row["P(SDTW+ > method)"] = (
            "-" if not p_better else interval(p_better, agg["p_low"], agg["p_high"])
        )
        rows.append(row)
    return rows


#: CSVs derived from committed records (path relative to the repository root -> rows builder;
#: a builder whose records do not exist yet returns no rows, and its CSV is left alone).
DERIVED: dict[str, Callable[[Path], list[dict[str, str]]]] = {
    "docs/humanoid_runs/runs.csv": humanoid_runs_rows,
    "docs/nav/ten_seeds.csv": nav_ten_seed_rows,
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
        rows = build(root)
        path = root / name
        if rows and (not path.is_file() or path.read_bytes().decode() != csv_text(rows)):
            stale.append(name)
    return stale


__all__ = [
    "DERIVED",
    "csv_text",
    "humanoid_runs_rows",
    "markdown_table",
    "nav_ten_seed_rows",
    "render_tables",
    "stale_derived",
    "stale_tables",
]
