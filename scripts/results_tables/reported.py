"""A reported sweep read back: the CSVs ``seqreward report`` wrote into a sweep directory.

A sweep directory holds the report's ``per_task.csv`` (one row per score x task x method: the
seed mean with its 95% bootstrap CI), ``aggregate.csv`` (per score x method: the IQM over tasks x
seeds and P(reference > method), rliable's CIs), ``summary.csv`` (one row per run, with the run's
``path`` inside the sweep) and ``sweep.json`` (the sweep file). ``reference`` is the method the
report compared the others with (``seqreward report --reference``; its column in
``aggregate.csv`` is ``p_<reference>_better``).

:class:`ReportedSweep` holds those files' rows (cells as the CSVs spell them); a
:class:`SummaryRun` is one ``summary.csv`` row as the package's
:func:`seqreward.experiments.report.score_matrices` reads a run, for the builders that compute
their own aggregates from the runs.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqreward.io import read_csv_rows

#: One CSV row: column -> cell, as written or read (a builder's cells already formatted).
Row = dict[str, str]


def interval(value: str, low: str, high: str) -> str:
    """``"0.50 [0.33, 0.67]"`` from a value and its CI bounds as a report writes them (strings);
    just the value when ``low`` is empty (no CI)."""
    return f"{float(value):.2f}" + (f" [{float(low):.2f}, {float(high):.2f}]" if low else "")


@dataclass
class ReportedSweep:
    """A reported sweep directory, its CSVs read once.

    Attributes: ``path`` the directory; ``config`` its ``sweep.json`` ({} without one); ``runs``
    the rows of ``summary.csv`` (the runs the report saw); ``per_task`` and ``aggregate`` the rows
    of ``per_task.csv`` and ``aggregate.csv`` (every score; [] without the file).
    """

    path: Path
    config: dict[str, Any]
    runs: list[Row]
    per_task: list[Row]
    aggregate: list[Row] = field(default_factory=list)

    @property
    def tasks(self) -> list[str]:
        """The tasks in the order the report lists them."""
        return list(dict.fromkeys(r["task"] for r in self.per_task))

    def in_sweep_order(self, methods: Iterable[str]) -> list[str]:
        """``methods`` in the order of the sweep file's ``rewards`` (unknown ones last)."""
        order = self.config.get("rewards", [])
        return sorted(methods, key=lambda m: order.index(m) if m in order else len(order))

    def cells(self, score: str) -> dict[tuple[str, str], Row]:
        """``per_task.csv``'s rows of ``score``: (task, method) -> row, in the report's order."""
        return {(r["task"], r["method"]): r for r in self.per_task if r["score"] == score}

    def aggregates(self, score: str) -> dict[str, Row]:
        """``aggregate.csv``'s rows of ``score``: method -> row, in the sweep file's order."""
        rows = {r["method"]: r for r in self.aggregate if r["score"] == score}
        return {m: rows[m] for m in self.in_sweep_order(rows)}


def read_sweep(path: str | Path) -> ReportedSweep | None:
    """The reported sweep at ``path`` (a directory), or None before its report
    (no ``per_task.csv``)."""
    path = Path(path)
    if not (path / "per_task.csv").is_file():
        return None
    config = (
        json.loads((path / "sweep.json").read_text()) if (path / "sweep.json").is_file() else {}
    )
    runs = read_csv_rows(path / "summary.csv") if (path / "summary.csv").is_file() else []
    aggregate = read_csv_rows(path / "aggregate.csv") if (path / "aggregate.csv").is_file() else []
    # the report writes a floor column only for an env that declares one (Meta-World does not)
    per_task = [{"floor": "", **row} for row in read_csv_rows(path / "per_task.csv")]
    return ReportedSweep(path, config, runs, per_task, aggregate)


def p_better(row: Row, reference: str) -> str:
    """P(reference > method) with its CI, or "-" where the report has none."""
    p = row.get(f"p_{reference}_better", "")
    return interval(p, row["p_low"], row["p_high"]) if p else "-"


class _ScoreCells(Mapping[str, float]):
    """A ``summary.csv`` row's cells as numbers, each converted when it is read (a row's other
    cells, its path or setting, are not numbers)."""

    def __init__(self, row: Row) -> None:
        self._row = row

    def __getitem__(self, key: str) -> float:
        return float(self._row[key])

    def __iter__(self) -> Iterator[str]:
        return iter(self._row)

    def __len__(self) -> int:
        return len(self._row)


@dataclass(frozen=True)
class SummaryRun:
    """One ``summary.csv`` row as :func:`seqreward.experiments.report.score_matrices` reads a
    run: ``reward`` the method it counts for (its reward, or a longer label of the caller's),
    its task and seed from the row, its scores the row's cells as numbers."""

    reward: str
    row: Row

    @property
    def task(self) -> str:
        """The run's task."""
        return self.row["task"]

    @property
    def seed(self) -> int:
        """The run's seed."""
        return int(self.row["seed"])

    @property
    def scores(self) -> Mapping[str, float]:
        """The row's cells as numbers (a cell that is not one raises when read)."""
        return _ScoreCells(self.row)


__all__ = ["ReportedSweep", "Row", "SummaryRun", "interval", "p_better", "read_sweep"]
