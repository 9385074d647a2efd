"""Learning-curve figures from run directories (any run with a ``metrics.csv``)."""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path

from seqreward.io import save_figure


def read_metrics(run_dir: str | Path) -> dict[str, list[float]]:
    """Columns of a run's ``metrics.csv`` as lists of floats (non-numeric columns skipped)."""
    with (Path(run_dir) / "metrics.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    columns: dict[str, list[float]] = {}
    for key in rows[0] if rows else []:
        try:
            columns[key] = [float(row[key]) for row in rows]
        except ValueError:
            continue
    return columns


def plot_learning_curves(
    panels: Mapping[str, Mapping[str, str | Path]],
    out: str | Path,
    metric: str = "success",
    floors: Mapping[str, float] | None = None,
    x: str = "step",
) -> Path:
    """One panel per key of ``panels`` (e.g. a task), one curve per ``{label: run_dir}``.

    Args:
        panels: ``{panel title: {curve label: run directory}}``.
        out: the PNG to write.
        metric: the ``metrics.csv`` column on the y axis; ``x``: the one on the x axis
            (``step`` or ``wall_seconds``).
        floors: ``{panel title: value}`` drawn as a dashed line (e.g. the still-standing floor).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 3.6), squeeze=False)
    for ax, (title, runs) in zip(axes[0], panels.items(), strict=True):
        for k, (label, run_dir) in enumerate(runs.items()):
            columns = read_metrics(run_dir)
            ax.plot(columns[x], columns[metric], label=label, color=f"C{k}", marker=".")
        if floors and title in floors:
            ax.axhline(floors[title], color="grey", ls="--", lw=1, label="still-standing floor")
        ax.set_title(title)
        ax.set_xlabel("environment steps" if x == "step" else x.replace("_", " "))
        ax.set_ylabel(metric.replace("_", " "))
        if metric == "success":
            ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = save_figure(out, fig, dpi=110)
    plt.close(fig)
    return path
