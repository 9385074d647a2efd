"""A report's statistics tables: per (task, method) seed means with bootstrap CIs, per method
the IQM over tasks x seeds and P(reference > method), and the compute each run took.

Each part returns the :data:`~seqreward.experiments.report.render.Block` list of its section
and, for the statistics, the rows of its CSV (``per_task.csv``, ``aggregate.csv``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.evaluation.statistics import (
    bootstrap_mean_ci,
    improvement_estimates,
    iqm_estimates,
)
from seqreward.experiments.plots import plot_intervals
from seqreward.experiments.report.cells import (
    count_span,
    csv_number,
    interval_text,
    number_text,
)
from seqreward.experiments.report.figures import FIGURES, method_colors
from seqreward.experiments.report.matrices import score_matrices
from seqreward.experiments.report.records import RunRecord
from seqreward.experiments.report.render import Block, table_block
from seqreward.experiments.report.scores import lower_is_better, score_table
from seqreward.experiments.sweep import slug
from seqreward.registry import get_env


def per_task_part(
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
        steps_text = count_span([r.steps for r in group])
        updates_text = count_span([r.updates for r in group])
        floor = next((r.floor for r in group if np.isfinite(r.floor)), np.nan)
        floor_cell = {"floor": csv_number(floor)} if floor_spec else {}
        row = [task, method, len(group)]
        for score in scores:
            values = [r.scores[score] for r in group if np.isfinite(r.scores[score])]
            if not values:
                row.append("-")
                continue
            low, high = bootstrap_mean_ci(values, reps=reps, seed=seed)
            mean = float(np.mean(values))
            row.append(f"{number_text(mean)} {interval_text(low, high)}")
            csv_rows.append(
                {
                    "setting": setting,
                    "score": score,
                    "task": task,
                    "method": method,
                    "n_seeds": len(values),
                    "seeds": " ".join(str(r.seed) for r in group if np.isfinite(r.scores[score])),
                    "mean": round(mean, 4),
                    "ci_low": csv_number(low),
                    "ci_high": csv_number(high),
                    **floor_cell,
                    "steps": steps_text,
                    "updates": updates_text,
                }
            )
        rows.append([*row, *([number_text(floor)] if floor_spec else []), steps_text, updates_text])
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
        table_block(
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


def aggregate_part(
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
                    number_text(point),
                    interval_text(low, high, why),
                    number_text(p[0]) if p else "-",
                    interval_text(p[1], p[2], why) if p else "-",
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
                    "iqm_low": csv_number(low),
                    "iqm_high": csv_number(high),
                    f"p_{reference}_better": round(p[0], 4) if p else "",
                    "p_low": csv_number(p[1]) if p else "",
                    "p_high": csv_number(p[2]) if p else "",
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
                colors=method_colors(methods),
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
        table_block(header, rows),
        *(("figure", (figure, "IQM and probability of improvement")) for figure in figures),
    ]
    return blocks, csv_rows


def compute_section(records: list[RunRecord]) -> list[Block]:
    """The compute section: per setting the runs, run-hours and median wall time, speed and
    reward share; then the same per run."""
    rows = [
        [
            r.setting,
            r.task,
            r.reward,
            r.seed,
            r.steps,
            count_span([r.updates]),
            number_text(r.wall_seconds, 1),
            number_text(r.steps_per_second, 0),
            number_text(100 * r.reward_share, 2),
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
                number_text(float(np.nansum(walls)) / 3600, 2),
                number_text(float(np.nanmedian(walls)), 1),
                number_text(float(np.nanmedian([r.steps_per_second for r in group])), 0),
                number_text(100 * float(np.nanmedian([r.reward_share for r in group])), 2),
            ]
        )
    return [
        ("h2", "Compute"),
        ("p", "Per setting (medians over runs; run-hours is the sum of wall times)."),
        table_block(
            ["setting", "runs", "run-hours", "wall s", "env steps/s", "reward share %"], totals
        ),
        ("p", "Per run."),
        table_block(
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
