"""Writing a report: every setting's section analysed, the CSVs, ``report.md`` and
``report.html`` written (:func:`write_report`, ``seqreward report DIR``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.experiments.report.figures import curves_part, gifs_part
from seqreward.experiments.report.records import (
    RunRecord,
    discover_runs,
    expected_runs,
    method_fields,
    method_order,
    runs_by_cell,
    summary_fields,
)
from seqreward.experiments.report.render import Block, html_page, markdown_page
from seqreward.experiments.report.scores import curve_table, score_table
from seqreward.experiments.report.tables import aggregate_part, compute_section, per_task_part
from seqreward.io import write_csv, write_text
from seqreward.registry import get_env, resolve_hook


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
    methods = method_order([r.reward for r in records])
    tasks = sorted({r.task for r in records})
    by_cell = runs_by_cell(records)
    cells = {(t, m): by_cell[(t, m)] for t in tasks for m in methods if (t, m) in by_cell}
    scores = [k for k in score_table() if any(np.isfinite(r.scores[k]) for r in records)]
    blocks, task_rows = per_task_part(setting, cells, reps, seed, scores, env)
    per_method = method_fields(records)
    if per_method:
        text = "; ".join(
            f"{name}: " + ", ".join(f"{m} {values[m]}" for m in methods if m in values)
            for name, values in per_method
        )
        blocks.insert(0, ("p", f"Set per method (the sweep's per_reward): {text}."))
    aggregate, aggregate_rows = aggregate_part(
        out, setting, records, methods, reference, reps, seed, scores, env
    )
    blocks += aggregate
    for column in curve_table():
        blocks += curves_part(out, setting, env, cells, methods, reps, seed, column)
    parts = resolve_hook(get_env(env).report.parts)
    if parts is not None:
        blocks += parts(out, setting, records, tasks, methods)
    blocks += gifs_part(cells, gif_budget)
    return blocks, task_rows, aggregate_rows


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
    records, expected, started, not_done = _finished_runs(root)
    written: dict[str, Path] = {}
    written["summary.csv"] = write_csv(
        out / "summary.csv", [r.row(root) for r in records], summary_fields(records)
    )
    header = _header(root, records, expected, len(started), not_done)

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
    blocks += compute_section(records)
    written["report.md"] = write_text(out / "report.md", markdown_page(blocks, out))
    written["report.html"] = write_text(
        out / "report.html", html_page(blocks, root.name or "report")
    )
    return written


def _finished_runs(root: Path) -> tuple[list[Any], dict[Path, int], list[Path], list[Path]]:
    """The runs under ``root`` the report pools: the finished runs at their sweep's steps, the
    runs their ``sweep.json`` files ask for (``{path: steps}``), the runs started but
    unfinished, and every run not pooled (missing, started but unfinished, or short of its
    sweep's steps), sorted."""
    records, unfinished = discover_runs(root)
    if not records:
        raise UsageError(
            f"no finished runs under {root} (a run directory holds summary.json and config.json)."
        )
    expected = {path.resolve(): steps for path, steps in expected_runs(root).items()}
    # a run trained to a smaller budget than its sweep asks for (the sweep's budget was raised,
    # or the run is its earlier, shorter record) is not finished: it is left out, not pooled
    short = [r for r in records if r.steps < expected.get(r.path.resolve(), 0)]
    records = [r for r in records if all(r is not s for s in short)]
    if not records:
        raise UsageError(
            f"no run under {root} has reached the steps its sweep.json asks for; "
            f"{len(short)} trained fewer: continue them with the same sweep command."
        )
    found = {r.path.resolve() for r in records}
    missing = [p for p in expected if p not in found]
    started = [p.resolve() for p in unfinished]  # one form of each path, merged here
    not_done = sorted({*missing, *started, *(r.path.resolve() for r in short)})
    return records, expected, started, not_done


def _header(
    root: Path, records: list[Any], expected: dict[Path, int], started: int, not_done: list[Path]
) -> list[Block]:
    """The report's title and what it holds: the runs pooled, a warning for a (task, method,
    seed) with two runs, and the runs not finished yet."""
    header: list[Block] = [
        ("h1", f"seqreward report: {root.name or root}"),
        (
            "p",
            f"{len(records)} finished run(s) under {root}"
            + (f", of the {len(expected)} its sweep.json asks for" if expected else "")
            + f"; {started} started but unfinished.",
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
    if not_done:
        listed = ", ".join(os.path.relpath(p, root) for p in not_done[:12])
        more = f" and {len(not_done) - 12} more" if len(not_done) > 12 else ""
        header.append(("p", f"Not finished yet (left out below): {listed}{more}."))
    return header
