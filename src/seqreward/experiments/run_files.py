"""Reading run directories: :func:`read_run` is the one reader (``config.json``,
``summary.json``, ``metrics.csv``) for reports, media and the command line, and
:func:`read_json_record` the one reader of a record (a sweep's too)."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from seqreward.errors import UsageError
from seqreward.io import read_csv_rows
from seqreward.registry import find_env_for_config


@dataclass(frozen=True)
class RunFiles:
    """A run directory as read by :func:`read_run`.

    Attributes:
        path: the run directory.
        record: ``config.json`` (``env``, ``env_module``, ``config``, ``argv``, ``versions``).
        summary: ``summary.json`` (None while the run has not finished); records written
            before the one schema get ``task`` from their config.
        metrics: ``metrics.csv`` as rows of strings (empty without one).
    """

    path: Path
    record: dict[str, Any]
    summary: dict[str, Any] | None
    metrics: list[dict[str, str]]

    @property
    def config(self) -> dict[str, Any]:
        return self.record.get("config", {})

    def columns(self) -> dict[str, list[float]]:
        """The numeric columns of ``metrics.csv`` (``{name: values}``; others skipped)."""
        return metric_columns(self.metrics)


def metric_columns(rows: Sequence[dict[str, str]]) -> dict[str, list[float]]:
    """Numeric columns of metrics rows: ``{name: values}`` (non-numeric columns skipped)."""
    columns: dict[str, list[float]] = {}
    for key in rows[0] if rows else []:
        try:
            columns[key] = [float(row[key]) for row in rows]
        except (TypeError, ValueError):
            continue
    return columns


def read_metrics(run_dir: str | Path) -> dict[str, list[float]]:
    """The numeric columns of a run's ``metrics.csv``."""
    return metric_columns(read_csv_rows(Path(run_dir) / "metrics.csv"))


def read_json_record(path: str | Path, required: Sequence[str] = ()) -> dict[str, Any] | None:
    """The JSON object in the record ``path`` (a run's ``config.json`` or ``summary.json``), or
    None when there is no such file.

    Raises:
        UsageError: ``path`` is not valid JSON, not an object, or lacks a ``required`` key (a
            record half-written by a killed process, or edited by hand), naming the file.
    """
    path = Path(path)
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise UsageError(f"{path}: not valid JSON ({error}); delete it or rerun the run.") from None
    if not isinstance(data, dict):
        raise UsageError(
            f"{path}: not a JSON object (a {type(data).__name__}); delete it or rerun the run."
        )
    require_keys(path, data, required)
    return data


def require_keys(path: str | Path, data: Mapping[str, Any], keys: Sequence[str]) -> None:
    """Raise a UsageError naming ``path`` and the first of ``keys`` its record ``data`` lacks."""
    missing = [key for key in keys if key not in data]
    if missing:
        raise UsageError(
            f"{path}: no {missing[0]!r} key (an incomplete record); delete it or rerun the run."
        )


def read_run(path: str | Path) -> RunFiles:
    """Read a run directory (``config.json``, ``summary.json``, ``metrics.csv``).

    Raises:
        UsageError: ``path`` has no readable ``config.json``, or a record that is not valid JSON.
    """
    path = Path(path)
    config_path = path / "config.json"
    if not config_path.is_file():
        raise UsageError(
            f"{path} is not a run directory (no config.json); runs are written by "
            "`seqreward train ENV --out DIR` or `seqreward sweep`."
        )
    record = read_json_record(config_path, required=("config",))
    if not isinstance(record["config"], dict):
        raise UsageError(f"{config_path} is not a run's config (its 'config' is not a mapping).")
    summary = read_json_record(path / "summary.json")
    if summary is not None and "task" not in summary:
        spec = find_env_for_config(record)
        if spec is not None and spec.task_field in record["config"]:
            summary = {"task": record["config"][spec.task_field], **summary}
    metrics_path = path / "metrics.csv"
    metrics = read_csv_rows(metrics_path) if metrics_path.is_file() else []
    return RunFiles(path, record, summary, metrics)
