"""The learner-budget study's learning curves, against agent steps and against gradient updates.

For each task of the study and each (reward, updates per step), the mean success steps per
episode over the recorded seeds at every evaluation (each run's ``metrics.csv``), plotted twice:
against agent steps (the same 150k for every ratio) and against the gradient updates made by
then (the count the run's saved config makes by that step: ``updates_made``, which a record's
own ``updates`` total checks where it has one). Reads the
study's records and the comparison's ORCA runs (the 0.125 column); writes
``docs/metaworld/budget_curves.csv`` and ``docs/metaworld/budget_curves.png``.

    python scripts/budget-curves.py
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from seqreward.envs.metaworld import MetaWorldConfig
from seqreward.experiments.run_files import read_run
from seqreward.io import save_figure, write_csv

REPO = Path(__file__).resolve().parents[1]
#: (records folder, its updates per step, the rewards of it the study uses)
SOURCES = (
    ("results/metaworld-cpu", "0.125", ("orca",)),
    ("results/metaworld-budget/env-0.125", "0.125", ("env",)),
    ("results/metaworld-budget/ratio-0.5", "0.5", ("orca", "env")),
    ("results/metaworld-budget/ratio-1.0", "1.0", ("orca",)),
)
TASKS = ("door-lock", "basketball", "door-open", "lever-pull", "window-open", "push")
FIELDS = ["task", "reward", "updates per step", "step", "updates", "success steps", "seeds"]


def curve_rows(root: Path = REPO) -> list[dict]:
    """One row per (task, reward, ratio, evaluation step): the mean over the recorded seeds."""
    points: dict[tuple, list[tuple[float, float]]] = defaultdict(list)
    for folder, ratio, rewards in SOURCES:
        for summary_path in sorted((root / folder / "runs").glob("*/*/*/summary.json")):
            run = summary_path.parent
            task, reward = run.parent.parent.name, run.parent.name
            if task not in TASKS or reward not in rewards:
                continue
            run_files = read_run(run)
            saved = run_files.config
            total = run_files.summary.get("updates")
            steps = int(run_files.summary["steps"])
            if total is not None and MetaWorldConfig.updates_made(saved, steps) != total:
                raise ValueError(f"{run}: updates_made disagrees with the recorded {total}")
            for row in run_files.metrics:
                step = int(row["step"])
                updates = MetaWorldConfig.updates_made(saved, step)
                points[(task, reward, ratio, step)].append((updates, float(row["success_steps"])))
    rows = []
    for (task, reward, ratio, step), values in sorted(points.items()):
        updates, success = np.mean(values, axis=0)
        rows.append(
            {
                "task": task,
                "reward": reward,
                "updates per step": ratio,
                "step": step,
                "updates": round(float(updates)),
                "success steps": round(float(success), 3),
                "seeds": len(values),
            }
        )
    return rows


def plot(rows: list[dict], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(TASKS), figsize=(3.0 * len(TASKS), 5.6), squeeze=False)
    styles = {"0.125": ":", "0.5": "-", "1.0": "--"}
    colors = {"orca": "tab:blue", "env": "tab:green"}
    for k, task in enumerate(TASKS):
        mine = [r for r in rows if r["task"] == task]
        for key in sorted({(r["reward"], r["updates per step"]) for r in mine}):
            line = [r for r in mine if (r["reward"], r["updates per step"]) == key]
            label = f"{key[0]} {key[1]} (n={max(r['seeds'] for r in line)})"
            style = {"ls": styles.get(key[1], "-."), "color": colors.get(key[0], "gray")}
            ys = [r["success steps"] for r in line]
            axes[0, k].plot([r["step"] / 1e3 for r in line], ys, label=label, **style)
            axes[1, k].plot([r["updates"] / 1e3 for r in line], ys, label=label, **style)
        top = max([r["success steps"] for r in mine] + [4.0])
        for row in range(2):
            axes[row, k].set_ylim(-0.03 * top, 1.05 * top)  # an all-zero task reads as zero
        axes[0, k].set_title(task, fontsize=9)
        axes[0, k].set_xlabel("agent steps (k)", fontsize=8)
        axes[1, k].set_xlabel("gradient updates (k)", fontsize=8)
        axes[0, k].legend(fontsize=6)
    for row in range(2):
        axes[row, 0].set_ylabel("success steps per episode\n(mean over seeds)", fontsize=8)
    fig.suptitle(
        "Meta-World budget study: the same runs against agent steps and updates", fontsize=10
    )
    fig.tight_layout()
    save_figure(out, fig, dpi=100)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "metaworld")
    args = parser.parse_args(argv)
    rows = curve_rows()
    write_csv(args.out / "budget_curves.csv", rows, FIELDS)
    plot(rows, args.out / "budget_curves.png")
    print(f"wrote {args.out}/budget_curves.csv ({len(rows)} points), budget_curves.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
