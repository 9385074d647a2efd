"""Predict, from `seqreward audit metaworld` alone, which reward learns which Meta-World task.

Reads each task's ``docs/metaworld/audit-<task>/audit_summary.csv`` (the scripted expert's
rank and margin among the reference policies, under each reward at the temperature the
comparison trains with) and writes ``docs/diagnosis/predictions-metaworld.csv``.

The rule, fixed before any run of the six new tasks: a reward is predicted to learn a task
when it ranks the expert first and its margin over the best other reference policy is at
least 0.6 of the spread. On the four tasks trained before (button-press, door-close,
window-open, door-lock) the rule gets 19 of 20 task x reward cells right (its one miss is
ORCA on door-lock: margin 0.85, no run learned it), so it is calibrated there: the six new
tasks are its test.

    python scripts/predict-metaworld.py --tasks door-open lever-pull ...
"""

from __future__ import annotations

import argparse
import csv
import os
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
# The audit's row for each reward at the comparison's tuned temperature
# (experiments/metaworld-cpu.yaml: SDTW+ gamma 0.1, ORCA tau 0.3, TemporalOT eps 0.01 = default).
TRAINED_ROW = {
    "sdtw+": "sdtw+ (gamma=0.1)",
    "orca": "orca (tau=0.3)",
    "temporal-ot": "temporal-ot",
    "ot": "ot",
    "dtw": "dtw",
}
MIN_MARGIN = 0.6
FIELDS = ["task", "reward", "audit_row", "expert_rank", "policies", "expert_margin", "prediction"]


def predict(task: str) -> list[dict[str, object]]:
    path = REPO / "docs" / "metaworld" / f"audit-{task}" / "audit_summary.csv"
    with open(path, newline="") as f:
        rows = {r["reward"]: r for r in csv.DictReader(f)}
    out = []
    for reward, label in TRAINED_ROW.items():
        row = rows[label]
        rank, _, policies = row["expert rank"].partition(" of ")
        margin = float(row["expert margin"])
        learns = int(rank) == 1 and margin >= MIN_MARGIN
        out.append(
            {
                "task": task,
                "reward": reward,
                "audit_row": label,
                "expert_rank": int(rank),
                "policies": int(policies),
                "expert_margin": f"{margin:+.2f}",
                "prediction": "learns" if learns else "does not learn",
            }
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", required=True)
    parser.add_argument("--out", default=str(REPO / "docs/diagnosis/predictions-metaworld.csv"))
    args = parser.parse_args()
    rows = [row for task in args.tasks for row in predict(task)]
    out = Path(args.out)
    fd, tmp = tempfile.mkstemp(dir=out.parent, suffix=".tmp")
    with os.fdopen(fd, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, out)
    print(f"wrote {out}: {sum(r['prediction'] == 'learns' for r in rows)} of {len(rows)} learn")


if __name__ == "__main__":
    main()
