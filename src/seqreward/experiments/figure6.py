"""The paper's Figure 6: PPO on both navigation demos with every reward (the main job).

``run_figure6`` trains every (demo, method, seed) run that has no ``summary.json`` yet, so an
interrupted job picks up where it stopped, then writes into ``out``::

    runs/<demo>/<method>/seed<k>/   one run directory each (see seqreward.training.nav)
    learning_curves.png             ordered success over steps, one panel per demo (Fig. 6)
    trajectories.png                final trajectory per method and demo, seed 9 (Fig. 12)
    results.csv, results.md         final success per run and per (demo, method) over seeds
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from seqreward.envs.gridnav import DEMOS
from seqreward.experiments.plots import plot_nav_trajectories
from seqreward.experiments.sweep import Sweep, run_path, run_sweep
from seqreward.io import save_figure, write_csv, write_text
from seqreward.rewards import METHODS
from seqreward.training.nav import load_metrics


def run_dir(out: Path, demo: str, method: str, seed: int) -> Path:
    return run_path(out, "nav", demo, method, "ppo", seed)


def run_figure6(
    out: str | Path,
    demos: list[str] | None = None,
    methods: list[str] | None = None,
    seeds: list[int] | None = None,
    steps: int = 100_000,
    workers: int = 2,
    options: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """Train what is missing (a nav :class:`~seqreward.experiments.sweep.Sweep`), then write
    the figures and tables. ``options``: further NavConfig fields. Returns one summary per run.
    """
    out = Path(out)
    demos = demos or list(DEMOS)
    methods = methods or list(METHODS)
    sweep = Sweep(
        env="nav",
        tasks=demos,
        rewards=methods,
        seeds=seeds or [9],
        steps=steps,
        options=options or {},
    )
    results = run_sweep(sweep, out, workers=workers)
    summaries = [r.summary for r in results]
    write_reports(out, demos, methods, list(sweep.seeds), summaries)
    return summaries


def write_reports(
    out: Path, demos: list[str], methods: list[str], seeds: list[int], summaries: list[dict]
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    write_csv(out / "results.csv", summaries, list(summaries[0]))

    by_key: dict[tuple[str, str], list[float]] = {}
    for s in summaries:
        by_key.setdefault((s["demo"], s["reward"]), []).append(s["final_success"])
    lines = ["| method | " + " | ".join(demos) + " |", "|---|" + "---|" * len(demos)]
    for m in methods:
        cells = []
        for d in demos:
            values = by_key[(d, m)]
            seed9 = next(
                (
                    s["final_success"]
                    for s in summaries
                    if s["demo"] == d and s["reward"] == m and s["seed"] == 9
                ),
                None,
            )
            text = f"{seed9:.2f}" if seed9 is not None else "-"
            if len(values) > 1:
                text += f" (mean {np.mean(values):.2f} over {len(values)} seeds)"
            cells.append(text)
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    shares = [s["reward_share"] for s in summaries]
    walls = [s["wall_seconds"] for s in summaries]
    lines += [
        "",
        f"Final ordered success at {summaries[0]['steps']} steps, seed 9"
        + (f" (and the mean over seeds {seeds})" if len(seeds) > 1 else "")
        + f". Wall time per run {np.median(walls):.0f} s (median), reward computation "
        f"{100 * np.median(shares):.1f}% of it.",
    ]
    write_text(out / "results.md", "\n".join(lines) + "\n")

    fig, axes = plt.subplots(1, len(demos), figsize=(6 * len(demos), 4), squeeze=False)
    for ax, d in zip(axes[0], demos, strict=True):
        for k, m in enumerate(methods):
            curves = [load_metrics(run_dir(out, d, m, s)) for s in seeds]
            steps = np.array([r["step"] for r in curves[0]])
            success = np.array([[r["success"] for r in c][: len(steps)] for c in curves])
            ax.plot(steps, success.mean(axis=0), label=m, color=f"C{k}", lw=1.6)
            if len(seeds) > 1:
                ax.fill_between(steps, success.min(0), success.max(0), color=f"C{k}", alpha=0.12)
        ax.set_title(f"2D-Navigation, {d} demo")
        ax.set_xlabel("environment steps")
        ax.set_ylabel("ordered success")
        ax.set_ylim(-0.05, 1.05)
    axes[0, -1].legend(fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.tight_layout()
    save_figure(out / "learning_curves.png", fig, dpi=110)
    plt.close(fig)

    seed = 9 if 9 in seeds else seeds[0]
    by_cell = {(s["demo"], s["reward"]): s for s in summaries if s["seed"] == seed}
    plot_nav_trajectories(by_cell, demos, methods, out / "trajectories.png")
