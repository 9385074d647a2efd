"""The report's 2D-Navigation part: the final path of every (demo, method) for one seed."""

from __future__ import annotations

import json
from pathlib import Path

from seqreward.envs.nav.plots import plot_nav_trajectories
from seqreward.experiments.report import FIGURES
from seqreward.experiments.sweep import slug


def nav_report_parts(out, setting, records, tasks, methods) -> list:
    """The report's nav part: the final path of every (demo, method) for one seed (Fig. 12)."""
    seeds = sorted({r.seed for r in records})
    shown = 9 if 9 in seeds else seeds[0]
    summaries = {}
    for r in (r for r in records if r.seed == shown):
        summary = json.loads((r.path / "summary.json").read_text())
        if "final_cells" in summary:
            summaries[(r.task, r.reward)] = summary
    if not summaries:
        return []
    figure = plot_nav_trajectories(
        summaries, tasks, methods, Path(out) / FIGURES / f"trajectories_{slug(setting)}.png"
    )
    return [
        ("h3", f"Final trajectories, seed {shown} (Fig. 12)"),
        ("figure", (figure, "final trajectories")),
    ]
