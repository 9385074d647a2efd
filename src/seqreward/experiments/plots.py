"""Learning-curve figures from run directories (any run with a ``metrics.csv``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from seqreward.io import save_figure


def _steps_label(x: float) -> str:
    """Tick label for an environment-step count: 500, 20k, 1.5M."""
    if abs(x) >= 1e6:
        return f"{x / 1e6:g}M"
    return f"{x / 1e3:g}k" if abs(x) >= 1e3 else f"{x:g}"


def score_limits(values: Sequence[float] | np.ndarray, pad: float = 0.05) -> tuple[float, float]:
    """Axis limits for a score: [0, 1] padded when every finite value lies in it (success
    fractions, probabilities), else from 0 (or the lowest value, if negative) to the highest,
    padded (counts such as Meta-World's success steps per episode)."""
    finite = np.asarray(values, dtype=float)
    finite = finite[np.isfinite(finite)]
    low = min(0.0, float(finite.min())) if finite.size else 0.0
    high = max(1.0, float(finite.max())) if finite.size else 1.0
    span = high - low
    return low - pad * span, high + pad * span


def plot_success_bands(
    panels: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]],
    out: str | Path,
    title: str = "",
    floors: Mapping[str, float] | None = None,
    columns: int = 3,
    colors: Mapping[str, str] | None = None,
    ylabel: str = "ordered success",
) -> Path:
    """Mean learning curve with its CI band, one panel per task (the paper's Fig. 8).

    Args:
        panels: ``{task: {method: (steps, mean, low, high)}}``, each array (S,); ``low`` and
            ``high`` all NaN (a single seed) draw no band.
        out: the PNG to write.
        title: the figure title.
        floors: ``{task: value}`` drawn as a dashed line (e.g. the still-standing floor).
        columns: panels per row.
        colors: ``{method: matplotlib color}`` (default: C0, C1, ... in order of appearance).
        ylabel: the y-axis label (the y range is :func:`score_limits` of every curve and band).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    n = max(1, len(panels))
    n_cols = min(columns, n)
    n_rows = -(-n // n_cols)
    fig, axes = plt.subplots(
        n_rows,
        n_cols,
        figsize=(4.6 * n_cols + 1.4, 3.4 * n_rows),
        squeeze=False,
        sharey=True,
        layout="constrained",
    )
    methods = list(dict.fromkeys(m for curves in panels.values() for m in curves))
    colors = {**{m: f"C{k}" for k, m in enumerate(methods)}, **(colors or {})}
    every = [np.concatenate(c[1:]) for curves in panels.values() for c in curves.values()]
    limits = score_limits(np.concatenate(every) if every else [])
    for ax, (task, curves) in zip(axes.flat, panels.items(), strict=False):
        for method, (steps, mean, low, high) in curves.items():
            color = colors[method]
            ax.plot(steps, mean, color=color, lw=1.6, label=method)
            if np.isfinite(low).any():
                ax.fill_between(steps, low, high, color=color, alpha=0.15, lw=0)
        if floors and task in floors:
            ax.axhline(floors[task], color="grey", ls="--", lw=1)
        ax.set_title(task, fontsize=10)
        ax.set_xlabel("environment steps")
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: _steps_label(x)))
        ax.set_ylim(*limits)
        ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel)
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_axis_off()
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right center", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=11)
    path = save_figure(out, fig, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_intervals(
    panels: Mapping[str, Mapping[str, tuple[float, float, float]]],
    out: str | Path,
    title: str = "",
    reference: Mapping[str, float] | None = None,
    colors: Mapping[str, str] | None = None,
) -> Path:
    """Point estimates with their CIs as horizontal intervals, one panel per metric (Fig. 7).

    Args:
        panels: ``{panel title: {row label: (point, low, high)}}``; a NaN interval (one run
            per task) draws the point alone.
        out: the PNG to write.
        title: the figure title.
        reference: ``{panel title: x}`` drawn as a dotted vertical line (e.g. 0.5 for a
            probability of improvement).
        colors: ``{row label: matplotlib color}`` (default: C0, C1, ... by row).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = max((len(v) for v in panels.values()), default=1)
    fig, axes = plt.subplots(
        1, len(panels), figsize=(max(7.0, 4.4 * len(panels)), 1.1 + 0.42 * rows), squeeze=False
    )
    for ax, (name, estimates) in zip(axes[0], panels.items(), strict=True):
        labels = list(estimates)
        for y, label in enumerate(labels):
            point, low, high = estimates[label]
            color = (colors or {}).get(label, f"C{y}")
            if np.isfinite(low) and np.isfinite(high):
                ax.barh(y, high - low, left=low, height=0.6, color=color, alpha=0.55)
            ax.plot([point, point], [y - 0.3, y + 0.3], color="black", lw=2)
        ax.set_yticks(range(len(labels)), labels)
        ax.invert_yaxis()
        ax.set_xlim(*score_limits([v for e in estimates.values() for v in e], pad=0.02))
        ax.set_title(name, fontsize=10)
        ax.grid(axis="x", alpha=0.3)
        if reference and name in reference:
            ax.axvline(reference[name], color="grey", ls=":", lw=1)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    path = save_figure(out, fig, dpi=110)
    plt.close(fig)
    return path
