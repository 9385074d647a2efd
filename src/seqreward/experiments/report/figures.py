"""A report's figures beside its tables: learning curves with their CI bands, and the final
policies' ``policy.gif`` rollouts; the folder the figures go in and each method's color."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.evaluation.statistics import curve_band
from seqreward.experiments.plots import plot_success_bands
from seqreward.experiments.report.records import RunRecord
from seqreward.experiments.report.render import Block
from seqreward.experiments.report.scores import curve_table
from seqreward.experiments.run_files import read_metrics
from seqreward.experiments.sweep import slug
from seqreward.registry import get_env

# The folder of a report's figures, beside report.md.
FIGURES = "report_figures"


def method_colors(names: Sequence[str]) -> dict[str, str]:
    """One color per method, the same in every figure (its place in the METHODS registry)."""
    from seqreward.rewards import METHODS

    known = list(METHODS)
    extra = sorted(set(names) - set(known))
    return {m: f"C{(known + extra).index(m) % 10}" for m in names}


def curves_part(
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
        colors=method_colors(methods),
        ylabel=name,
    )
    title = get_env(env).report.curve_title
    return [
        ("h3", title + ("" if column == "success" else f": {name}")),
        ("p", caption),
        ("figure", (figure, f"learning curves: {name}")),
    ]


def gifs_part(cells: Mapping[tuple[str, str], list[RunRecord]], budget: list[int]) -> list[Block]:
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
