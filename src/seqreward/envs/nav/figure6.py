"""The paper's Figure 6: PPO on both navigation demos with every reward (the main job).

``run_figure6`` trains every (demo, method, seed) run that has no ``summary.json`` yet, so an
interrupted job picks up where it stopped, then writes into ``out``::

    runs/<demo>/<method>/seed<k>/   one run directory each (see seqreward.envs.nav.run), with
                                    the default settings (one-hot observation)
    learning_curves.png             ordered success over steps, one panel per demo (Fig. 6);
                                    paper-settings runs dashed
    trajectories.png                final trajectory per method and demo, seed 9 (Fig. 12)
    results.csv, results.md         final success per run and per (setting, demo, method)
    results_table.csv               the table of results.md (what the README renders)

The runs of ``paper_methods`` with the paper's literal settings
(:data:`seqreward.envs.nav.run.PAPER_SETTINGS`) go to the sibling ``<out>-paper-settings/``, so
that ``seqreward report`` on either directory never mixes the two settings.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from seqreward.envs.nav.env import DEMOS
from seqreward.envs.nav.plots import plot_nav_trajectories
from seqreward.envs.nav.run import PAPER_SETTINGS, load_metrics
from seqreward.experiments.sweep import Sweep, run_path, run_sweep
from seqreward.io import save_figure, write_csv, write_text

# The seven rewards of the paper's Figure 6 (later additions to METHODS are not in it).
FIGURE6_METHODS = ("ot", "dtw", "sdtw", "dtw+", "sdtw+", "temporal-ot", "orca")


def paper_dir(out: Path) -> Path:
    """Where the paper-settings runs of the Figure 6 job in ``out`` go."""
    return out.with_name(f"{out.name}-paper-settings")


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
    paper_methods: list[str] | None = None,
) -> list[dict[str, Any]]:
    """Train what is missing (nav :class:`~seqreward.experiments.sweep.Sweep` s), then write
    the figures and tables.

    Args:
        options: further NavConfig fields for the default-settings runs.
        paper_methods: methods also trained with the paper's literal settings (``["sdtw+"]``;
            ``[]`` for none), into :func:`paper_dir`, for the same ``steps``.

    Returns:
        One summary per run, each with a ``setting`` entry (``default`` or ``paper``).
    """
    out = Path(out)
    demos = demos or list(DEMOS)
    methods = methods or list(FIGURE6_METHODS)
    paper_methods = ["sdtw+"] if paper_methods is None else paper_methods
    seeds = seeds or [9]
    sweeps = [("default", out, methods, options or {})]
    if paper_methods:
        paper = {k: v for k, v in PAPER_SETTINGS.items() if k != "steps"}
        sweeps.append(("paper", paper_dir(out), paper_methods, paper))
    summaries = []
    for setting, where, rewards, opts in sweeps:
        sweep = Sweep(
            env="nav",
            tasks=demos,
            rewards=rewards,
            seeds=seeds,
            steps=steps,
            options=opts,
        )
        results = run_sweep(sweep, where, workers=workers)
        summaries += [{"setting": setting, **r.summary} for r in results]
    write_reports(out, demos, methods, seeds, summaries)
    return summaries


def write_reports(
    out: Path, demos: list[str], methods: list[str], seeds: list[int], summaries: list[dict]
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fields = list(dict.fromkeys(k for s in summaries for k in s))
    write_csv(out / "results.csv", summaries, fields)

    by_key: dict[tuple[str, str, str], list[dict]] = {}
    for s in summaries:
        by_key.setdefault(
            (s.get("setting", "default"), s.get("task", s.get("demo")), s["reward"]), []
        ).append(s)
    rows = [("default", m) for m in methods]
    rows += [("paper", m) for m in methods if ("paper", demos[0], m) in by_key]
    lines = ["| setting | method | " + " | ".join(demos) + " |", "|---|---|" + "---|" * len(demos)]
    table = []
    for setting, m in rows:
        cells = []
        for d in demos:
            runs = by_key.get((setting, d, m), [])
            values = [r["final_success"] for r in runs]
            seed9 = next((r["final_success"] for r in runs if r["seed"] == 9), None)
            text = f"{seed9:.2f}" if seed9 is not None else "-"
            if len(values) > 1:
                text += f" (mean {np.mean(values):.2f}, min {min(values):.2f} over {len(values)})"
            cells.append(text)
        lines.append(f"| {setting} | {m} | " + " | ".join(cells) + " |")
        table.append({"setting": setting, "method": m, **dict(zip(demos, cells, strict=True))})
    write_csv(out / "results_table.csv", table, ["setting", "method", *demos])
    shares = [s["reward_share"] for s in summaries]
    walls = [s["wall_seconds"] for s in summaries]
    lines += [
        "",
        "Final ordered success, seed 9"
        + (f" (and mean, min over seeds {seeds})" if len(seeds) > 1 else "")
        + ". default: one-hot observation; paper: the paper's Table 1 with the release's "
        f"observation. Wall time per run {np.median(walls):.0f} s (median), reward "
        f"computation {100 * np.median(shares):.1f}% of it.",
    ]
    write_text(out / "results.md", "\n".join(lines) + "\n")

    fig, axes = plt.subplots(1, len(demos), figsize=(6 * len(demos), 4), squeeze=False)
    for ax, d in zip(axes[0], demos, strict=True):
        for setting, m in rows:
            k = methods.index(m)
            where = out if setting == "default" else paper_dir(out)
            curves = [load_metrics(run_dir(where, d, m, s)) for s in seeds]
            steps = np.array([r["step"] for r in curves[0]])
            success = np.array([[r["success"] for r in c][: len(steps)] for c in curves])
            style = "-" if setting == "default" else "--"
            label = m if setting == "default" else f"{m} (paper settings)"
            ax.plot(steps, success.mean(axis=0), style, label=label, color=f"C{k}", lw=1.6)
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
    by_cell = {
        (s.get("task", s.get("demo")), s["reward"]): s
        for s in summaries
        if s["seed"] == seed and s.get("setting", "default") == "default"
    }
    plot_nav_trajectories(by_cell, demos, methods, out / "trajectories.png")
