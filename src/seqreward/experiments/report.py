"""Reports over run directories: ``seqreward report DIR``.

Finds every run under DIR (a directory holding ``summary.json`` and ``config.json``, of any
registered env, from a sweep or not) and writes::

    DIR/summary.csv          one row per run: task, reward, seed, algo, its scores, compute
    DIR/per_task.csv         per (setting, score, task, method): mean over seeds, 95% bootstrap
                             CI (and the env's floor, when it declares one)
    DIR/aggregate.csv        per (setting, score, method): IQM over tasks x seeds and
                             P(reference > method), with rliable's stratified-bootstrap 95% CIs
    DIR/report.md            the tables and figures (figures in DIR/report_figures/)
    DIR/report.html          the same, self-contained: figures and policy.gif rollouts embedded

The scores: every run's final success and the mean of its last three evaluations
(:data:`SCORES`), and those the env declares (``EnvSpec.report.scores``, which also names the
shared two in the env's own words); learning curves of ``success`` and the env's other curves
(``EnvSpec.report.curves``). The statistics are :mod:`seqreward.evaluation.statistics`'.

A *setting* is an algorithm plus whatever config fields differ between runs of that algorithm
(``crossq (crossq_critic_width=1024)``); seeds are pooled within a setting only. With one seed
a CI is undefined and shown as ``n/a``; runs a sweep has not finished yet (``DIR/sweep.json``
lists them) are counted and listed, not guessed.
"""

from __future__ import annotations

import base64
import html
import json
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.evaluation.statistics import (
    bootstrap_mean_ci,
    curve_band,
    improvement_estimates,
    iqm_estimates,
)
from seqreward.experiments.plots import plot_intervals, plot_success_bands
from seqreward.experiments.run_files import read_metrics, read_run
from seqreward.experiments.sweep import nearest_sweep_file, slug, sweep_from_mapping
from seqreward.io import write_csv, write_text
from seqreward.registry import find_env_for_config, get_env

FIGURES = "report_figures"
# Config fields that identify a run within a setting rather than define the setting.
RUN_FIELDS = ("demo", "task", "reward", "seed", "steps", "algo", "threads")
# The scores every run has: summary.json key -> (table column, label); an env names them in its
# own words and adds its own (EnvSpec.report.scores). A run without a score has NaN there, and a
# score no run has is left out of the report.
SCORES = {
    "final_success": ("success", "success (final evaluation)"),
    "last3_success": ("success, last 3", "success (mean of the last 3 evaluations)"),
}
# metrics.csv columns every run has, drawn as learning curves: column -> y-axis label.
CURVES = {"success": "success"}


def score_table(env: str | None = None) -> dict[str, tuple[str, str]]:
    """:data:`SCORES` and the scores every registered env adds (``EnvSpec.report.scores``); an
    env's own names for the shared scores apply to that ``env`` only."""
    from seqreward.registry import env_names

    table = dict(SCORES)
    for name in env_names():
        extra = declared_scores(name)
        table.update((k, v) for k, v in extra.items() if k not in SCORES)
    if env is not None:
        table.update(declared_scores(env))
    return table


def declared_scores(env: str) -> dict[str, tuple[str, str]]:
    """``env``'s scores: its ``ReportSpec.scores``, or, for an env that names none, the final
    and last-3 values of each of its run class's ``summary_scores`` (besides success), marked
    where lower is better."""
    spec = get_env(env)
    if spec.report.scores:
        return dict(spec.report.scores)
    lower = set(getattr(spec.run_class, "lower_is_better", ()))
    scores = {}
    for name in getattr(spec.run_class, "summary_scores", ()):
        if name == "success":
            continue
        mark = " (lower is better)" if name in lower else ""
        scores[f"final_{name}"] = (f"{name}{mark}", f"{name} (final evaluation){mark}")
        scores[f"last3_{name}"] = (
            f"{name}, last 3{mark}",
            f"{name} (mean of the last 3 evaluations){mark}",
        )
    return scores


def lower_is_better(env: str | None) -> set[str]:
    """The summary keys of ``env``'s scores that are better when lower."""
    if env is None:
        return set()
    names = getattr(get_env(env).run_class, "lower_is_better", ())
    return {f"{prefix}_{n}" for n in names for prefix in ("final", "best", "last3")}


def curve_table(env: str | None = None) -> dict[str, str]:
    """:data:`CURVES` and the curves every registered env adds (``EnvSpec.report.curves``); an
    env's own names for the shared curves apply to that ``env`` only."""
    from seqreward.registry import env_names

    table = dict(CURVES)
    for name in env_names():
        extra = get_env(name).report.curves
        table.update((k, v) for k, v in extra.items() if k not in CURVES)
    if env is not None:
        table.update(get_env(env).report.curves)
    return table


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
            f: _csv(self.scores[f]) if f in self.scores else getattr(self, f)
            for f in summary_fields([self])
            if f != "path"
        }
        row["updates"] = _count(self.updates)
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


# -- finding runs ----------------------------------------------------------------------------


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
    files = read_run(path)
    record, config, summary = files.record, files.config, files.summary
    kind = find_env_for_config(record)  # an env whose module is not importable: UsageError
    if kind is None or summary is None:
        return None
    env, task = kind.name, config[kind.task_field]
    algo = kind.algo_of(config)
    defaults = kind.config_defaults()  # fields a config file predates take their defaults;
    config = {**defaults, **{k: v for k, v in config.items() if k in defaults}}  # renamed: gone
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


def _method_fields(records: Sequence[RunRecord]) -> list[tuple[str, dict[str, Any]]]:
    """The config fields that differ between the runs of one setting (only fields set per
    reward can), each with its value per method."""
    names = sorted({k for r in records for k in r.config} - set(RUN_FIELDS))
    found = []
    for name in names:
        if len({json.dumps(r.config.get(name)) for r in records}) > 1:
            found.append((name, {r.reward: r.config.get(name) for r in records}))
    return found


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
    order = _method_order([r.reward for r in records])
    records.sort(key=lambda r: (r.setting, r.task, order.index(r.reward), r.seed))
    return records, started


def _method_colors(names: Sequence[str]) -> dict[str, str]:
    """One color per method, the same in every figure (its place in the METHODS registry)."""
    from seqreward.rewards import METHODS

    known = list(METHODS)
    extra = sorted(set(names) - set(known))
    return {m: f"C{(known + extra).index(m) % 10}" for m in names}


def _method_order(names: Sequence[str]) -> list[str]:
    from seqreward.rewards import METHODS

    known = [m for m in METHODS if m in names]
    return known + sorted(set(names) - set(known))


def expected_runs(root: Path) -> list[Path]:
    """The run directories ``root/sweep.json`` asks for (empty without a sweep file)."""
    path = root / "sweep.json"
    if not path.is_file():
        return []
    try:
        sweep = sweep_from_mapping(json.loads(path.read_text()), source=str(path))
        return [run.path for run in sweep.runs(root)]
    except ValueError as error:
        warnings.warn(f"ignoring {path}: {error}", stacklevel=2)
        return []


def score_matrices(
    records: Sequence[RunRecord], methods: Sequence[str], score: str = "final_success"
) -> tuple[dict[str, np.ndarray], list[str], str]:
    """(runs, tasks) matrices of one :data:`SCORES` score per method, as rliable wants them.

    Only tasks every method has a run on are kept, and per method the first ``k`` seeds of
    each task, ``k`` its smallest seed count over those tasks (a matrix needs equal columns).

    Returns:
        ``(matrices, tasks, note)``: ``{method: (k_method, n_tasks)}``, the tasks kept, and a
        sentence on what was left out ("" when nothing was).
    """
    by_key: dict[tuple[str, str], list[RunRecord]] = {}
    for r in records:
        by_key.setdefault((r.reward, r.task), []).append(r)
    all_tasks = sorted({r.task for r in records})
    tasks = [t for t in all_tasks if all((m, t) in by_key for m in methods)]
    notes = []
    if len(tasks) < len(all_tasks):
        left_out = ", ".join(sorted(set(all_tasks) - set(tasks)))
        notes.append(f"tasks without a run of every method left out: {left_out}")
    matrices = {}
    for m in methods:
        if not tasks:
            continue
        k = min(len(by_key[(m, t)]) for t in tasks)
        counts = {len(by_key[(m, t)]) for t in tasks}
        if len(counts) > 1:
            notes.append(f"{m}: {k} seeds per task used (some tasks have more)")
        columns = [
            [r.scores[score] for r in sorted(by_key[(m, t)], key=lambda r: r.seed)][:k]
            for t in tasks
        ]
        matrices[m] = np.array(columns, dtype=float).T
    return matrices, tasks, "; ".join(notes)


# -- the report ------------------------------------------------------------------------------


def _fmt(x: float, digits: int = 2) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _fmt_ci(low: float, high: float, why: str = "1 seed") -> str:
    if not (np.isfinite(low) and np.isfinite(high)):
        return f"n/a ({why})"
    return f"[{low:.2f}, {high:.2f}]"


Block = tuple[str, Any]  # ("h1".."h3" | "p" | "table" | "figure" | "gifs", payload)


def _table(header: list[str], rows: list[list[Any]]) -> Block:
    return ("table", (header, rows))


def _by_cell(records: Sequence[RunRecord]) -> dict[tuple[str, str], list[RunRecord]]:
    """``{(task, method): runs sorted by seed}``."""
    cells: dict[tuple[str, str], list[RunRecord]] = {}
    for r in sorted(records, key=lambda r: r.seed):
        cells.setdefault((r.task, r.reward), []).append(r)
    return cells


def _per_task_part(
    setting: str,
    cells: Mapping[tuple[str, str], list[RunRecord]],
    reps: int,
    seed: int,
    scores: Sequence[str],
    env: str | None = None,
) -> tuple[list[Block], list[dict[str, Any]]]:
    """Mean of each score per (task, method) with its bootstrap CI over seeds (labels:
    ``env``'s names)."""
    labels = score_table(env)
    floor_spec = get_env(env).report.floor if env is not None else None
    rows, csv_rows = [], []
    for (task, method), group in cells.items():
        steps_text = _span([r.steps for r in group])
        updates_text = _span([r.updates for r in group])
        floor = next((r.floor for r in group if np.isfinite(r.floor)), np.nan)
        floor_cell = {"floor": _csv(floor)} if floor_spec else {}
        row = [task, method, len(group)]
        for score in scores:
            values = [r.scores[score] for r in group if np.isfinite(r.scores[score])]
            if not values:
                row.append("-")
                continue
            low, high = bootstrap_mean_ci(values, reps=reps, seed=seed)
            mean = float(np.mean(values))
            row.append(f"{_fmt(mean)} {_fmt_ci(low, high)}")
            csv_rows.append(
                {
                    "setting": setting,
                    "score": score,
                    "task": task,
                    "method": method,
                    "n_seeds": len(values),
                    "seeds": " ".join(str(r.seed) for r in group if np.isfinite(r.scores[score])),
                    "mean": round(mean, 4),
                    "ci_low": _csv(low),
                    "ci_high": _csv(high),
                    **floor_cell,
                    "steps": steps_text,
                    "updates": updates_text,
                }
            )
        rows.append([*row, *([_fmt(floor)] if floor_spec else []), steps_text, updates_text])
    legend = "; ".join(f"{labels[s][0]}: {labels[s][1]}" for s in scores)
    floor_text = f" Floor: {floor_spec[1]}." if floor_spec else ""
    floor_column = ["floor"] if floor_spec else []
    blocks = [
        ("h3", "Per task and method"),
        (
            "p",
            "Mean over seeds with a 95% percentile bootstrap CI over seeds "
            f"({reps} resamples). Columns: {legend}.{floor_text} Steps: agent steps; "
            "updates: the learner's gradient updates.",
        ),
        _table(
            [
                "task",
                "method",
                "seeds",
                *(labels[s][0] for s in scores),
                *floor_column,
                "steps",
                "updates",
            ],
            rows,
        ),
    ]
    return blocks, csv_rows


def _aggregate_part(
    out: Path,
    setting: str,
    records: Sequence[RunRecord],
    methods: list[str],
    reference: str,
    reps: int,
    seed: int,
    scores: Sequence[str],
    env: str | None = None,
) -> tuple[list[Block], list[dict[str, Any]]]:
    """Per score: IQM per method and P(reference > method), rliable's stratified-bootstrap
    CIs; one table over the scores, one figure per score (labels: ``env``'s)."""
    labels = score_table(env)
    why = "1 seed per task"
    rows, csv_rows, texts, figures = [], [], [], []
    for score in scores:
        scored = [r for r in records if np.isfinite(r.scores[score])]
        matrices, kept, note = score_matrices(scored, methods, score)
        if not matrices:
            continue
        iqm = iqm_estimates(matrices, reps=reps, seed=seed)
        sign = -1.0 if score in lower_is_better(env) else 1.0  # P(better): lower, for these
        signed = {m: sign * x for m, x in matrices.items()}
        poi = improvement_estimates(signed, reference, reps, seed) if reference in matrices else {}
        text = f"{labels[score][0]}: {len(kept)} task(s)"
        if reference not in matrices:
            text += f", no {reference} runs on every task: no probability of improvement"
        texts.append(text + (f" (note: {note})" if note else ""))
        for m in (m for m in methods if m in iqm):
            point, low, high = iqm[m]
            p = poi.get(m)
            rows.append(
                [
                    labels[score][0],
                    m,
                    matrices[m].shape[0],
                    _fmt(point),
                    _fmt_ci(low, high, why),
                    _fmt(p[0]) if p else "-",
                    _fmt_ci(p[1], p[2], why) if p else "-",
                ]
            )
            csv_rows.append(
                {
                    "setting": setting,
                    "score": score,
                    "method": m,
                    "tasks": len(kept),
                    "runs_per_task": matrices[m].shape[0],
                    "iqm": round(point, 4),
                    "iqm_low": _csv(low),
                    "iqm_high": _csv(high),
                    f"p_{reference}_better": round(p[0], 4) if p else "",
                    "p_low": _csv(p[1]) if p else "",
                    "p_high": _csv(p[2]) if p else "",
                }
            )
        poi_title = f"P({reference} > method)"
        panels = {f"IQM of {labels[score][1]}": {m: iqm[m] for m in methods if m in iqm}}
        if poi:
            panels[poi_title] = {m: poi[m] for m in methods if m in poi}
        suffix = "" if score == "final_success" else f"_{score}"
        figures.append(
            plot_intervals(
                panels,
                out / FIGURES / f"aggregate_{slug(setting)}{suffix}.png",
                title=f"{setting}: {len(kept)} task(s), 95% stratified-bootstrap CIs",
                reference={poi_title: 0.5},
                colors=_method_colors(methods),
            )
        )
    if not rows:
        return [], []
    text = (
        f"Interquartile mean over tasks x seeds, stratified-bootstrap 95% CIs (rliable, {reps} "
        f"resamples), and the probability that {reference} beats each method; "
        + "; ".join(texts)
        + "."
    )
    poi_title = f"P({reference} > method)"
    header = ["score", "method", "seeds/task", "IQM", "95% CI", poi_title, "95% CI"]
    blocks = [
        ("h3", "Aggregate: IQM and probability of improvement"),
        ("p", text),
        _table(header, rows),
        *(("figure", (figure, "IQM and probability of improvement")) for figure in figures),
    ]
    return blocks, csv_rows


def _curves_part(
    out: Path,
    setting: str,
    env: str,
    cells: Mapping[tuple[str, str], list[RunRecord]],
    methods: list[str],
    reps: int,
    seed: int,
    column: str = "success",
) -> list[Block]:
    """Mean learning curve of one ``metrics.csv`` column (:func:`curve_table`) and its CI band
    per (task, method), one panel per task, the env's floor (when it declares one) on each."""
    floor_spec = get_env(env).report.floor
    panels: dict[str, dict[str, Any]] = {}
    floors: dict[str, float] = {}
    for (task, method), group in cells.items():
        series = []
        for r in group:
            columns = read_metrics(r.path) if (r.path / "metrics.csv").is_file() else {}
            if columns.get("step") and columns.get(column):
                series.append((np.array(columns["step"]), np.array(columns[column])))
            if floor_spec and np.isfinite(r.floor):
                floors[task] = r.floor
        if series:
            panels.setdefault(task, {})[method] = curve_band(series, reps=reps, seed=seed)
    if not panels:
        return []
    single = all(len(group) == 1 for group in cells.values())
    band = "1 seed: no CI band" if single else "band: 95% bootstrap CI over seeds"
    name = curve_table(env)[column]
    caption = f"Mean {name} over seeds ({band})."
    if floors:
        caption += f" Dashed: {floor_spec[1]}."
    suffix = "" if column == "success" else f"_{column}"
    figure = plot_success_bands(
        panels,
        out / FIGURES / f"curves_{slug(setting)}{suffix}.png",
        title=f"{setting}: {name}",
        floors=floors,
        colors=_method_colors(methods),
        ylabel=name,
    )
    title = get_env(env).report.curve_title
    return [
        ("h3", title + ("" if column == "success" else f": {name}")),
        ("p", caption),
        ("figure", (figure, f"learning curves: {name}")),
    ]


def _gifs_part(cells: Mapping[tuple[str, str], list[RunRecord]], budget: list[int]) -> list[Block]:
    """One ``policy.gif`` per (task, method), its lowest seed; embedded while ``budget[0]``
    bytes last (the rest are linked)."""
    gifs = []
    for (task, method), group in cells.items():
        run = next((r for r in group if (r.path / "policy.gif").is_file()), None)
        if run is None:
            continue
        size = (run.path / "policy.gif").stat().st_size
        embed = budget[0] >= size
        budget[0] -= size if embed else 0
        caption = f"{task} / {method}, seed {run.seed}: {run.final_success:.2f}"
        gifs.append((run.path / "policy.gif", caption, embed))
    return [("h3", "Final policy rollouts"), ("gifs", gifs)] if gifs else []


def _analyse_setting(
    out: Path,
    setting: str,
    records: list[RunRecord],
    reps: int,
    seed: int,
    reference: str,
    gif_budget: list[int],
) -> tuple[list[Block], list[dict[str, Any]], list[dict[str, Any]]]:
    """Every part of one setting's section; returns (blocks, per-task rows, aggregate rows)."""
    env = records[0].env
    methods = _method_order([r.reward for r in records])
    tasks = sorted({r.task for r in records})
    by_cell = _by_cell(records)
    cells = {(t, m): by_cell[(t, m)] for t in tasks for m in methods if (t, m) in by_cell}
    scores = [k for k in score_table() if any(np.isfinite(r.scores[k]) for r in records)]
    blocks, task_rows = _per_task_part(setting, cells, reps, seed, scores, env)
    per_method = _method_fields(records)
    if per_method:
        text = "; ".join(
            f"{name}: " + ", ".join(f"{m} {values[m]}" for m in methods if m in values)
            for name, values in per_method
        )
        blocks.insert(0, ("p", f"Set per method (the sweep's per_reward): {text}."))
    aggregate, aggregate_rows = _aggregate_part(
        out, setting, records, methods, reference, reps, seed, scores, env
    )
    blocks += aggregate
    for column in curve_table():
        blocks += _curves_part(out, setting, env, cells, methods, reps, seed, column)
    parts = get_env(env).report.parts
    if isinstance(parts, str):  # "module:function", imported when a report needs it
        import importlib

        module, _, name = parts.partition(":")
        parts = getattr(importlib.import_module(module), name)
    if parts is not None:
        blocks += parts(out, setting, records, tasks, methods)
    blocks += _gifs_part(cells, gif_budget)
    return blocks, task_rows, aggregate_rows


def _count(x: float) -> int | str:
    """A count's CSV cell: the whole number, or empty when unknown (NaN)."""
    return int(x) if np.isfinite(x) else ""


def _span(values: Sequence[float]) -> str:
    """Counts of a cell's runs as text: ``n``, ``low-high``, or ``-`` when none is known."""
    known = sorted({int(v) for v in values if np.isfinite(v)})
    if not known:
        return "-"
    return str(known[0]) if len(known) == 1 else f"{known[0]}-{known[-1]}"


def _csv(x: float) -> float | str:
    """A CSV cell: the number rounded, or empty when undefined (NaN)."""
    return round(float(x), 4) if np.isfinite(x) else ""


def _compute_section(records: list[RunRecord]) -> list[Block]:
    rows = [
        [
            r.setting,
            r.task,
            r.reward,
            r.seed,
            r.steps,
            _span([r.updates]),
            _fmt(r.wall_seconds, 1),
            _fmt(r.steps_per_second, 0),
            _fmt(100 * r.reward_share, 2),
        ]
        for r in records
    ]
    totals = []
    for setting in sorted({r.setting for r in records}):
        group = [r for r in records if r.setting == setting]
        walls = np.array([r.wall_seconds for r in group])
        totals.append(
            [
                setting,
                len(group),
                _fmt(float(np.nansum(walls)) / 3600, 2),
                _fmt(float(np.nanmedian(walls)), 1),
                _fmt(float(np.nanmedian([r.steps_per_second for r in group])), 0),
                _fmt(100 * float(np.nanmedian([r.reward_share for r in group])), 2),
            ]
        )
    return [
        ("h2", "Compute"),
        ("p", "Per setting (medians over runs; run-hours is the sum of wall times)."),
        _table(["setting", "runs", "run-hours", "wall s", "env steps/s", "reward share %"], totals),
        ("p", "Per run."),
        _table(
            [
                "setting",
                "task",
                "method",
                "seed",
                "steps",
                "updates",
                "wall s",
                "env steps/s",
                "reward %",
            ],
            rows,
        ),
    ]


def write_report(
    root: str | Path,
    out: str | Path | None = None,
    reps: int = 2000,
    seed: int = 0,
    reference: str = "sdtw+",
    max_gif_megabytes: float = 40.0,
) -> dict[str, Path]:
    """Analyse every run under ``root`` and write the CSVs, ``report.md`` and ``report.html``.

    Args:
        root: a sweep directory (or any directory holding run directories).
        out: where the report goes (default ``root``).
        reps: bootstrap resamples for every CI.
        seed: seed of the bootstrap RNGs (the report is deterministic).
        reference: the method whose probability of improvement over each other is reported.
        max_gif_megabytes: policy.gif bytes embedded in the HTML at most (the rest linked).

    Returns:
        ``{name: path}`` of the files written.
    """
    root = Path(root)
    out = Path(out) if out is not None else root
    if reps < 10:
        raise UsageError(f"reps must be >= 10 bootstrap resamples, got {reps}.")
    records, unfinished = discover_runs(root)
    if not records:
        raise UsageError(
            f"no finished runs under {root} (a run directory holds summary.json and config.json)."
        )
    expected = expected_runs(root)
    found = {r.path.resolve() for r in records}
    missing = [p for p in expected if p.resolve() not in found]

    written: dict[str, Path] = {}
    written["summary.csv"] = write_csv(
        out / "summary.csv", [r.row(root) for r in records], summary_fields(records)
    )
    header: list[Block] = [
        ("h1", f"seqreward report: {root.name or root}"),
        (
            "p",
            f"{len(records)} finished run(s) under {root}"
            + (f", of the {len(expected)} its sweep.json asks for" if expected else "")
            + f"; {len(unfinished)} started but unfinished.",
        ),
    ]
    seen: dict[tuple[str, str, str, int], int] = {}
    for r in records:
        key = (r.setting, r.task, r.reward, r.seed)
        seen[key] = seen.get(key, 0) + 1
    twice = [k for k, n in seen.items() if n > 1]
    if twice:
        shown = ", ".join(f"{t} {m} seed {s}" for _, t, m, s in twice[:6])
        header.append(
            (
                "p",
                f"Warning: {len(twice)} (task, method, seed) have more than one run under "
                f"{root} (e.g. {shown}); each counts as a run.",
            )
        )
    not_done = sorted({*missing, *unfinished})
    if not_done:
        listed = ", ".join(os.path.relpath(p, root) for p in not_done[:12])
        more = f" and {len(not_done) - 12} more" if len(not_done) > 12 else ""
        header.append(("p", f"Not finished yet (left out below): {listed}{more}."))

    sections, task_rows, aggregate_rows = [], [], []
    gif_budget = [int(max_gif_megabytes * 1e6)]
    for setting in sorted({r.setting for r in records}):
        group = [r for r in records if r.setting == setting]
        section, t_rows, a_rows = _analyse_setting(
            out, setting, group, reps, seed, reference, gif_budget
        )
        sections.append((setting, group[0].env, section))
        task_rows += t_rows
        aggregate_rows += a_rows
    if task_rows:
        names = list(dict.fromkeys(k for row in task_rows for k in row))
        written["per_task.csv"] = write_csv(out / "per_task.csv", task_rows, names)
    if aggregate_rows:
        names = list(dict.fromkeys(k for row in aggregate_rows for k in row))
        written["aggregate.csv"] = write_csv(out / "aggregate.csv", aggregate_rows, names)

    blocks = list(header)
    for setting, env, section in sections:
        blocks.append(("h2", f"{setting} ({env})"))
        blocks += section
    blocks += _compute_section(records)
    written["report.md"] = write_text(out / "report.md", _markdown(blocks, out))
    written["report.html"] = write_text(out / "report.html", _html(blocks, root.name or "report"))
    return written


# -- rendering -------------------------------------------------------------------------------


def _markdown(blocks: list[Block], root: Path) -> str:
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


def _html(blocks: list[Block], title: str) -> str:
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
