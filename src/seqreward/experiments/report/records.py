"""Run discovery: every finished run under a report directory, read into a :class:`RunRecord`.

A run directory holds ``config.json`` and, once finished, ``summary.json`` (of any registered
env, from a sweep or not); run directories do not nest. A record's *setting* is its algorithm
plus the config fields that tell its runs from the other runs of that algorithm (seeds are
pooled within a setting only); a field its sweep file sets ``per_reward`` is part of the
method instead. ``root/sweep.json`` lists the runs a sweep asks for (:func:`expected_runs`).
"""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.experiments.report.cells import csv_count, csv_number
from seqreward.experiments.report.scores import score_table
from seqreward.experiments.run_files import read_metrics, read_run, require_keys
from seqreward.experiments.sweep import nearest_sweep_file, sweep_from_mapping
from seqreward.registry import find_env_for_config, get_env

# Config fields that identify a run within a setting rather than define the setting.
RUN_FIELDS = ("demo", "task", "reward", "seed", "steps", "algo", "threads")

SUMMARY_FIELDS = [
    "setting",
    "env",
    "algo",
    "task",
    "reward",
    "seed",
    "steps",
    "updates",
    "final_success",
    "best_success",
    "last3_success",
    "wall_seconds",
    "steps_per_second",
    "reward_share",
    "path",
]


@dataclass(frozen=True)
class RunRecord:
    """One finished run, read from its directory.

    Attributes:
        path: the run directory.
        env: the registered env's name.
        setting: the algorithm plus the config fields that tell it from other runs of that
            algorithm under the same report directory (see :func:`discover_runs`).
        task: the run's task (the value of its env's task field).
        config: the run's resolved config (``config.json``'s ``config``).
        floor: the run's value of its env's floor score (``EnvSpec.report.floor``; NaN
            without one).
        scores: ``{score_table() key: value}``, NaN where the run has no such score.
        updates: the gradient updates the run made (``summary.json``'s count; for records
            that predate it, what its config made, ``config_class.updates_made``; NaN for a
            learner that counts none).
    """

    path: Path
    env: str
    algo: str
    setting: str
    task: str
    reward: str
    seed: int
    steps: int
    updates: float
    final_success: float
    best_success: float
    wall_seconds: float
    steps_per_second: float
    reward_share: float
    floor: float
    config: Mapping[str, Any]
    scores: Mapping[str, float]

    def row(self, root: Path) -> dict[str, Any]:
        """The record as a ``summary.csv`` row (``path`` relative to ``root``)."""
        row = {
            f: csv_number(self.scores[f]) if f in self.scores else getattr(self, f)
            for f in summary_fields([self])
            if f != "path"
        }
        row["updates"] = csv_count(self.updates)
        row["path"] = os.path.relpath(self.path, root)
        return row


def summary_fields(records: Sequence[RunRecord]) -> list[str]:
    """``summary.csv``'s columns: :data:`SUMMARY_FIELDS`, then the scores the records' envs
    declare (``EnvSpec.report.scores``) and any other score some of ``records`` have."""
    declared = {k for env in {r.env for r in records} for k in get_env(env).report.scores}
    extra = [
        k
        for k in score_table()
        if k not in SUMMARY_FIELDS
        and (k in declared or any(np.isfinite(r.scores.get(k, np.nan)) for r in records))
    ]
    return [*SUMMARY_FIELDS[:-4], *extra, *SUMMARY_FIELDS[-4:]]


def _walk_runs(root: Path) -> tuple[list[Path], list[Path]]:
    """Directories with ``summary.json`` + ``config.json`` (finished) and with ``config.json``
    alone (started, not finished), sorted. Run directories do not nest."""
    finished, started = [], []
    for current, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d not in ("tb", "checkpoint"))
        if "config.json" in files:
            (finished if "summary.json" in files else started).append(Path(current))
            dirs[:] = []
    return finished, started


def _read_run(path: Path) -> dict[str, Any] | None:
    """The fields of a :class:`RunRecord` (all but ``setting``) of the finished run at ``path``;
    None for a run of no registered env or without a summary. A summary without its
    ``final_success`` is a UsageError naming it."""
    files = read_run(path)
    record, config, summary = files.record, files.config, files.summary
    kind = find_env_for_config(record)  # an env whose module is not importable: UsageError
    if kind is None or summary is None:
        return None
    require_keys(path / "summary.json", summary, ("final_success",))
    env, task = kind.name, config[kind.task_field]
    algo = kind.algo_of(config)
    defaults = kind.config_defaults()  # fields a config file predates take their defaults;
    config = {**defaults, **{k: v for k, v in config.items() if k in defaults}}  # renamed: gone
    if "requested_reward" in record:  # auto: its own method; what it chose is no setting
        config |= {"reward": record["requested_reward"], "reward_options": {}}
    best = summary.get("best_success")
    if best is None and (path / "metrics.csv").is_file():
        best = max(read_metrics(path).get("success", [np.nan]))
    wall = float(summary.get("wall_seconds", np.nan))
    steps = int(summary.get("steps", config.get("steps", 0)))
    updates = summary.get("updates")
    if updates is None and hasattr(kind.config_class, "updates_made"):  # an older record
        updates = kind.config_class.updates_made(files.config, steps)
    speed = summary.get("steps_per_second")
    if speed is None:  # a record that predates the field; its wall time rounded to 0 s: nan
        speed = steps / wall if wall > 0 else np.nan
    return {
        "path": path,
        "env": env,
        "algo": algo,
        "task": str(task),
        "reward": str(config["reward"]),
        "seed": int(config["seed"]),
        "steps": steps,
        "updates": float(updates) if updates is not None else np.nan,
        "final_success": float(summary["final_success"]),
        "best_success": float(best if best is not None else np.nan),
        "wall_seconds": wall,
        "steps_per_second": float(speed),
        "reward_share": float(summary.get("reward_share", np.nan)),
        "floor": float(summary.get(kind.report.floor[0], np.nan)) if kind.report.floor else np.nan,
        "config": config,
        "scores": _scores(summary, path),
    }


def _scores(summary: Mapping[str, Any], path: Path) -> dict[str, float]:
    """The run's :data:`SCORES` from its summary; a ``last3_*`` score the summary predates is
    taken from ``metrics.csv`` (runs written before the summary held it)."""
    from seqreward.evaluation.ordered import tail_mean

    scores = {k: float(summary[k]) if k in summary else np.nan for k in score_table()}
    columns = None
    for key in (k for k in score_table() if k.startswith("last3_") and not np.isfinite(scores[k])):
        if columns is None:
            columns = read_metrics(path) if (path / "metrics.csv").is_file() else {}
        values = columns.get(key.removeprefix("last3_"))
        if values:
            scores[key] = tail_mean(values)
    return scores


def _setting_labels(
    runs: Sequence[Mapping[str, Any]], per_reward: Sequence[frozenset[str]]
) -> list[str]:
    """``algo`` plus ``field=value`` for each config field that varies among that algo's runs.

    ``per_reward[i]``: the fields run i's sweep set per reward (its ``sweep.json``'s
    ``per_reward``); such a field is part of the method, not of the setting, while each reward's
    runs agree on it."""
    labels = []
    by_algo: dict[tuple[str, str], list[int]] = {}
    for i, run in enumerate(runs):
        by_algo.setdefault((run["env"], run["algo"]), []).append(i)
    varying = {}
    for key, members in by_algo.items():
        group = [runs[i] for i in members]
        declared = frozenset().union(*(per_reward[i] for i in members))
        names = sorted({k for run in group for k in run["config"]} - set(RUN_FIELDS))
        varying[key] = [
            k
            for k in names
            if _distinct(group, k) > 1
            and not (k in declared and _distinct_per_reward(group, k) == 1)
        ]
    for run in runs:
        extra = [f"{k}={run['config'].get(k)}" for k in varying[(run["env"], run["algo"])]]
        labels.append(run["algo"] + (f" ({', '.join(extra)})" if extra else ""))
    return labels


def _distinct(runs: Sequence[Mapping[str, Any]], field: str) -> int:
    """How many values the config ``field`` takes among ``runs``."""
    return len({json.dumps(r["config"].get(field)) for r in runs})


def _distinct_per_reward(runs: Sequence[Mapping[str, Any]], field: str) -> int:
    """The most values ``field`` takes among the runs of one reward."""
    rewards = {r["config"]["reward"] for r in runs}
    return max(_distinct([r for r in runs if r["config"]["reward"] == m], field) for m in rewards)


def _per_reward_fields(path: Path, root: Path, cache: dict[Path, frozenset[str]]) -> frozenset[str]:
    """The ``per_reward`` fields of the sweep file nearest above run ``path`` (up to ``root``);
    a broken file declares nothing (:func:`expected_runs` warns)."""
    sweep_file = nearest_sweep_file(path, root)
    if sweep_file is None:
        return frozenset()
    if sweep_file not in cache:
        try:
            data = json.loads(sweep_file.read_text()).get("per_reward") or {}
            cache[sweep_file] = frozenset(k for fields in data.values() for k in fields)
        except (json.JSONDecodeError, AttributeError, TypeError):
            cache[sweep_file] = frozenset()
    return cache[sweep_file]


def discover_runs(root: str | Path) -> tuple[list[RunRecord], list[Path]]:
    """Every finished run under ``root`` and every started but unfinished run directory.

    Returns:
        ``(records, unfinished)``: records sorted by (setting, task, method order, seed).
    """
    root = Path(root)
    if not root.is_dir():
        raise UsageError(f"report directory {str(root)!r} does not exist.")
    finished, started = _walk_runs(root)
    runs = [r for r in (_read_run(p) for p in finished) if r is not None]
    cache: dict[Path, frozenset[str]] = {}
    declared = [_per_reward_fields(run["path"], root, cache) for run in runs]
    records = [
        RunRecord(setting=label, **run)
        for run, label in zip(runs, _setting_labels(runs, declared), strict=True)
    ]
    order = method_order([r.reward for r in records])
    records.sort(key=lambda r: (r.setting, r.task, order.index(r.reward), r.seed))
    return records, started


def method_order(names: Sequence[str]) -> list[str]:
    """``names`` (methods) in the order of the METHODS registry, unregistered ones last, sorted."""
    from seqreward.rewards import METHODS

    known = [m for m in METHODS if m in names]
    return known + sorted(set(names) - set(known))


def expected_runs(root: Path) -> dict[Path, int]:
    """``{run directory: its step budget}`` of the runs ``root/sweep.json`` asks for (empty
    without a sweep file)."""
    path = root / "sweep.json"
    if not path.is_file():
        return {}
    try:
        sweep = sweep_from_mapping(json.loads(path.read_text()), source=str(path))
        return {run.path: run.config.steps for run in sweep.runs(root)}
    except ValueError as error:
        warnings.warn(f"ignoring {path}: {error}", stacklevel=2)
        return {}


def runs_by_cell(records: Sequence[RunRecord]) -> dict[tuple[str, str], list[RunRecord]]:
    """``{(task, method): its runs sorted by seed}``."""
    cells: dict[tuple[str, str], list[RunRecord]] = {}
    for r in sorted(records, key=lambda r: r.seed):
        cells.setdefault((r.task, r.reward), []).append(r)
    return cells


def method_fields(records: Sequence[RunRecord]) -> list[tuple[str, dict[str, Any]]]:
    """The config fields that differ between the runs of one setting (only fields set per
    reward can), each with its value per method."""
    names = sorted({k for r in records for k in r.config} - set(RUN_FIELDS))
    found = []
    for name in names:
        if len({json.dumps(r.config.get(name)) for r in records}) > 1:
            found.append((name, {r.reward: r.config.get(name) for r in records}))
    return found
