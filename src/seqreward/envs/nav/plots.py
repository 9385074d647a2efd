"""2D-Navigation's figures: the final path of every (demo, method) on the grid."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seqreward.envs.nav.env import START, parse_demo, render_grid
from seqreward.io import save_figure


def plot_nav_trajectories(
    summaries: Mapping[tuple[str, str], Mapping[str, Any]],
    demos: Sequence[str],
    methods: Sequence[str],
    out: str | Path,
) -> Path:
    """The final path of every (demo, method) on the grid (the paper's Fig. 12).

    Args:
        summaries: ``{(demo, method): nav summary.json}``; a missing pair is drawn as an empty,
            labelled panel (a sweep still running).
        demos, methods: the rows and columns.
        out: the PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(demos), len(methods), figsize=(2.2 * len(methods), 1.9 * len(demos)), squeeze=False
    )
    for i, d in enumerate(demos):
        for j, m in enumerate(methods):
            ax = axes[i, j]
            ax.set_axis_off()
            s = summaries.get((d, m))
            if s is None:
                ax.set_title(f"{m}: missing", fontsize=8)
                continue
            cells = [tuple(int(v) for v in c.split(",")) for c in s["final_cells"].split()]
            ax.imshow(render_grid([START, *cells], parse_demo(d), cell_px=40))
            ax.set_title(f"{m}: {s['final_success']:.2f}", fontsize=8)
        axes[i, 0].text(
            -0.1,
            0.5,
            d,
            transform=axes[i, 0].transAxes,
            rotation=90,
            ha="right",
            va="center",
            fontsize=8,
        )
    fig.tight_layout()
    path = save_figure(out, fig, dpi=110)
    plt.close(fig)
    return path


def plot_soft_optimal(rows: Sequence[Any], out: str | Path, title: str = "") -> Path:
    """Greedy soft-optimal ordered success against the temperature, one line per method.

    Args:
        rows: :class:`~seqreward.envs.nav.audit.SoftOptimalRow` objects (or mappings with
            ``method``, ``alpha``, ``greedy_success`` and ``expected_success``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def get(row: Any, key: str) -> Any:
        return row[key] if isinstance(row, Mapping) else getattr(row, key)

    methods = list(dict.fromkeys(get(r, "method") for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for k, method in enumerate(methods):
        mine = sorted(
            (r for r in rows if get(r, "method") == method), key=lambda r: get(r, "alpha")
        )
        alphas = [get(r, "alpha") for r in mine]
        jitter = 0.012 * (k - len(methods) / 2)  # keep overlapping lines visible
        for ax, key in zip(axes, ("greedy_success", "expected_success"), strict=True):
            values = [get(r, key) + jitter for r in mine]
            ax.plot(alphas, values, marker="o", ms=3.5, lw=1.4, color=f"C{k}", label=method)
    for ax, label in zip(
        axes, ("greedy soft-optimal path", "soft-optimal policy (mean)"), strict=True
    ):
        ax.set_xscale("log")
        ax.invert_xaxis()
        ax.set_xlabel("temperature alpha (PPO's ent_coef)")
        ax.set_title(label, fontsize=10)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("ordered success")
    axes[1].legend(fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5))
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_figure(out, fig, dpi=110)
    plt.close(fig)
    return Path(out)
