"""The repository's results tables, rendered from the CSV files they summarise, never by hand.

Not part of the installed package: what renders the repository's own pages (README.md and
docs/*.md, from docs/tables.yaml, by scripts/render-results.py) lives beside them, in
``scripts/results_tables/`` (this module: the Markdown markers and the table file; the row
builders by what they read: :mod:`results_tables.reported` (a reported sweep's files, read
back), :mod:`results_tables.sweep_rows` (one or several sweeps' tables),
:mod:`results_tables.budget` (budgets), :mod:`results_tables.tuning` (a tuning sweep's
choice), :mod:`results_tables.audits` (reward audits), :mod:`results_tables.records`
(single-run records, encoder evaluations, fidelity) and :mod:`results_tables.claims`
(published claims checked on a sweep)). It reads what the
installed ``seqreward`` writes (sweeps, reports, run records) and uses its statistics. Import it
with ``scripts/`` on ``sys.path`` (the script puts it there; so do the tests).

A table in a Markdown file sits between two marker lines::

    <!-- results-table: tables/figure6.csv -->
    | method | demo | ... |
    <!-- /results-table -->

and :func:`render_tables` rewrites what lies between them from the CSV (path relative to a root
directory): one column per CSV column, in order, values exactly as the CSV spells them (whoever
writes the CSV chooses the precision). An optional ``columns=a,b,c`` after the path keeps those
columns in that order. :func:`stale_tables` lists the tables that disagree with their CSV.

Some of those CSVs are themselves derived from records (sweep reports, run summaries). A table
file (YAML) declares them, one entry per derived CSV::

    pages: [README.md, pages/*.md]       # Markdown files whose marked tables are rendered
    tables:
      tables/sweep_success.csv:          # the derived CSV, relative to the root
        rows: tasks-by-method            # one of BUILDERS
        sweep: sweeps/my-sweep           # its arguments; path arguments relative to the root
        score: final_success

:func:`load_tables` reads it, :func:`derive` builds one entry's rows, :func:`write_derived`
writes every CSV whose records exist and :func:`stale_derived` lists those that differ from
what their records give today. A new table is a new entry: no code changes.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from seqreward.io import write_text

from .audits import inspect_return_rows, miss_kind_rows, policy_audit_rows, policy_return_rows
from .budget import (
    budget_decision_rows,
    budget_rows,
    budget_study_rows,
    ceiling_rows,
    learner_budget_rows,
)
from .claims import claim_rows
from .records import (
    encoder_rows,
    fidelity_rows,
    json_column_rows,
    record_curve_rows,
    run_record_rows,
)
from .reported import Row
from .sweep_rows import method_rows, score_rows, seed_budget_rows, sweep_cell_rows, task_rows
from .tuning import tuning_rows

MARKER = re.compile(
    r"^<!-- results-table: (?P<path>\S+)(?: columns=(?P<columns>\S+))? -->\n"
    r"(?P<body>.*?)"
    r"^<!-- /results-table -->$",
    re.MULTILINE | re.DOTALL,
)


@dataclass(frozen=True)
class Builder:
    """A row builder and the names of its arguments that are paths (``paths``, resolved
    against the root the table file's paths are relative to, also inside lists of mappings);
    ``bootstraps``: it draws its own bootstrap intervals (seconds per table, where the others
    read what a report computed), so a quick check leaves its CSVs out."""

    build: Callable[..., list[Row]]
    paths: frozenset[str] = frozenset()
    bootstraps: bool = False


#: The row builders a table file can name (its ``rows:``): name -> builder (see each
#: function for its arguments).
BUILDERS: dict[str, Builder] = {
    "methods-by-task": Builder(method_rows, frozenset({"sweep", "soft_optimum"})),
    "tasks-by-method": Builder(task_rows, frozenset({"sweep"})),
    "scores-by-task": Builder(score_rows, frozenset({"sweep"})),
    "seed-budget": Builder(seed_budget_rows, frozenset({"sweep"})),
    "budget-by-method": Builder(budget_rows, frozenset({"sweep"}), bootstraps=True),
    "sweep-cells": Builder(sweep_cell_rows, frozenset({"sweep"})),
    "tuning-choice": Builder(tuning_rows, frozenset({"sweep"})),
    "policy-audit": Builder(policy_audit_rows, frozenset({"audit"})),
    "policy-returns": Builder(policy_return_rows, frozenset({"audit"})),
    "miss-kinds": Builder(miss_kind_rows, frozenset({"validation", "audit", "sweep", "plan"})),
    "claims": Builder(claim_rows, frozenset({"sweep"})),
    "inspect-returns": Builder(inspect_return_rows, frozenset({"sweep", "inspect"})),
    "run-records": Builder(run_record_rows, frozenset({"records"})),
    "record-curves": Builder(record_curve_rows, frozenset({"records"})),
    "encoder-evals": Builder(encoder_rows, frozenset({"folder"})),
    "fidelity": Builder(fidelity_rows, frozenset({"folder"})),
    "json-columns": Builder(json_column_rows, frozenset({"folder"})),
    "learner-budget": Builder(learner_budget_rows, frozenset({"sweep", "records"})),
    "budget-study": Builder(budget_study_rows, frozenset({"sweep"})),
    "budget-decision": Builder(budget_decision_rows, frozenset({"sweep"}), bootstraps=True),
    "ceiling": Builder(ceiling_rows, frozenset({"sweep", "ceiling"})),
}


def markdown_table(path: str | Path, columns: list[str] | None = None) -> str:
    """The Markdown table of the CSV file at ``path`` (header row from the CSV's header);
    ``columns``: only these columns, in this order (default: all, in the CSV's order)."""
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


def _columns(match: re.Match) -> list[str] | None:
    return match["columns"].split(",") if match["columns"] else None


def render_tables(text: str, root: str | Path) -> str:
    """``text`` (a Markdown document) with every marked table regenerated from its CSV, whose
    marker path is relative to ``root``."""
    root = Path(root)

    def replace(match: re.Match) -> str:
        header = match.group(0).splitlines()[0]
        table = markdown_table(root / match["path"], _columns(match))
        return f"{header}\n{table}<!-- /results-table -->"

    return MARKER.sub(replace, text)


def stale_tables(text: str, root: str | Path) -> list[str]:
    """Marker paths of the tables in ``text`` (a Markdown document) that differ from their CSV
    under ``root``."""
    root = Path(root)
    return [
        match["path"]
        for match in MARKER.finditer(text)
        if match["body"] != markdown_table(root / match["path"], _columns(match))
    ]


def csv_text(rows: list[Row]) -> str:
    """The CSV file :func:`seqreward.io.write_csv` writes for ``rows`` (dicts with the same
    keys, the first one's keys as the header)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\r\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def load_tables(path: str | Path) -> dict[str, Any]:
    """The table file at ``path`` (YAML): a mapping with ``tables`` (derived CSV path -> its
    builder ``rows`` and arguments) and optionally ``pages`` (glob patterns of Markdown files).
    Each entry is checked to name a known builder."""
    spec = yaml.safe_load(Path(path).read_text()) or {}
    tables = spec.get("tables") or {}
    if not isinstance(tables, Mapping):
        raise ValueError(f"{path}: 'tables' must map CSV paths to their rows")
    for name, entry in tables.items():
        if not isinstance(entry, Mapping) or entry.get("rows") not in BUILDERS:
            kind = entry.get("rows") if isinstance(entry, Mapping) else entry
            raise ValueError(
                f"{path}: table {name} names rows {kind!r}; known builders: {sorted(BUILDERS)}"
            )
    return {"pages": list(spec.get("pages") or []), "tables": dict(tables)}


def _resolve(value: Any, paths: frozenset[str], root: Path, key: str | None = None) -> Any:
    """``value`` with the strings under a key in ``paths`` made paths under ``root``, at any
    depth of mappings and lists."""
    if isinstance(value, Mapping):
        return {k: _resolve(v, paths, root, k) for k, v in value.items()}
    if isinstance(value, list):
        return [_resolve(v, paths, root, key) for v in value]
    if key in paths and isinstance(value, str):
        return root / value
    return value


def derive(entry: Mapping[str, Any], root: str | Path) -> list[Row]:
    """The rows of one table-file entry (``rows``: the builder's name, the rest its arguments,
    paths relative to ``root``); [] while its records do not exist."""
    args = dict(entry)
    builder = BUILDERS[args.pop("rows")]
    return builder.build(**_resolve(args, builder.paths, Path(root)))


def _derived(
    tables: Mapping[str, Mapping[str, Any]], root: Path, quick: bool = False
) -> Iterator[tuple[str, str]]:
    """(name, CSV text) of each derived CSV whose records give rows but differs on disk;
    ``quick``: those of builders that bootstrap are not derived."""
    for name, entry in tables.items():
        if quick and BUILDERS[entry["rows"]].bootstraps:
            continue
        rows = derive(entry, root)
        path = root / name
        if rows and (not path.is_file() or path.read_bytes().decode() != csv_text(rows)):
            yield name, csv_text(rows)


def write_derived(tables: Mapping[str, Mapping[str, Any]], root: str | Path) -> list[str]:
    """Write every derived CSV of ``tables`` (a table file's ``tables``) under ``root`` whose
    records exist (one without rows is left alone); the names of those that changed."""
    root = Path(root)
    changed = []
    for name, text in _derived(tables, root):
        write_text(root / name, text)
        changed.append(name)
    return changed


def stale_derived(
    tables: Mapping[str, Mapping[str, Any]], root: str | Path, quick: bool = False
) -> list[str]:
    """The derived CSVs of ``tables`` (a table file's ``tables``) under ``root`` that differ from
    what their records give today (or are missing while their records exist); ``quick``: only
    among those whose builder does not bootstrap (:attr:`Builder.bootstraps`)."""
    return [name for name, _ in _derived(tables, Path(root), quick)]


def pages(patterns: list[str], root: str | Path) -> list[Path]:
    """The Markdown files under ``root`` matching ``patterns`` (globs relative to ``root``), each
    once, in pattern order then name order."""
    root = Path(root)
    found: dict[Path, None] = {}
    for pattern in patterns:
        found |= dict.fromkeys(sorted(p for p in root.glob(pattern) if p.is_file()))
    return list(found)


__all__ = [
    "BUILDERS",
    "MARKER",
    "Builder",
    "csv_text",
    "derive",
    "load_tables",
    "markdown_table",
    "pages",
    "render_tables",
    "stale_derived",
    "stale_tables",
    "write_derived",
]
