"""Issue 45's prospective test on eight Meta-World tasks no run has touched: each task's
diagnosis and the predictions, committed together before any of their runs.

    python scripts/predict-fifty.py diagnose          # docs/diagnosis/fifty/<task>/
    python scripts/predict-fifty.py predict           # docs/diagnosis/predictions-fifty.csv
    python scripts/predict-fifty.py predict --check   # compare only; exit 1 when stale

``diagnose`` runs ``seqreward diagnose metaworld`` on each task's demo: ORCA's random ``fast``
warp, 3 sections, misalign seed 0 (ORCA's ``medium`` indices exist only for its ten tasks).
It writes ``diagnosis.csv``, ``summary.csv`` and ``diagnosis.png``, and skips a task whose
summary is already written.

``predict`` writes one row per task and reward: ORCA, SDTW+, TemporalOT, and the recommended
reward where it is none of these rows (another reward, or one of these at another
temperature). Each of the three is its reward's own row of the diagnosis (the row without a
factor: what ``train metaworld --reward R`` runs), with:
- its rank, margin and flags;
- the shipped calibration's chance that it trains (``load_calibration("metaworld")``), beside
  its bin's cell count and base rate;
- the call: ``learns`` at a chance of at least :data:`LEARNS_AT`.

``env``, the task's own reward, is the runs' ceiling. The diagnosis does not score it, so it
has no row. ``predict`` refuses to write once a run is recorded under
``results/metaworld-fifty/``: the predictions come before the runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
DIAGNOSES = REPO / "docs" / "diagnosis" / "fifty"
PREDICTIONS = REPO / "docs" / "diagnosis" / "predictions-fifty.csv"
RECORDS = REPO / "results" / "metaworld-fifty"
# Issue 45's eight, soccer replaced by plate-slide (docs/diagnosis.md says why)
TASKS = (
    "button-press-wall",
    "coffee-button",
    "disassemble",
    "door-unlock",
    "faucet-open",
    "peg-unplug-side",
    "pick-place",
    "plate-slide",
)
REWARDS = ("orca", "sdtw+", "temporal-ot")
DEMO_FLAGS = ["--misalign", "fast", "--sections", "3", "--misalign-seed", "0"]
LEARNS_AT = 0.5
FIELDS = [
    "task",
    "reward",
    "recommended",
    "options",
    "rank",
    "ranked",
    "margin",
    "flags",
    "chance",
    "bin_cells",
    "base_rate",
    "call",
]


def diagnose(tasks: tuple[str, ...] = TASKS, out: Path = DIAGNOSES) -> None:
    """Each task's diagnosis into ``out/<task>/`` (a task already written is skipped)."""
    from seqreward.cli import main

    for task in tasks:
        folder = out / task
        if (folder / "summary.csv").is_file():
            print(f"{task}: written, skipped")
            continue
        argv = ["diagnose", "metaworld", "--task", task, *DEMO_FLAGS, "--out", str(folder)]
        if main([*argv, "--no-progress"]) != 0:
            raise SystemExit(f"{task}: the diagnosis failed")


def prediction_rows(summaries: dict[str, Path], calibration: Any) -> list[dict[str, Any]]:
    """The predictions: per task (``{task: its summary.csv}``), the own row of each of
    :data:`REWARDS` and of the recommended reward, scored by ``calibration``
    (a :class:`~seqreward.diagnosis.calibration.Calibration`)."""
    from seqreward.io import read_csv_rows

    rows = []
    for task, path in summaries.items():
        summary = read_csv_rows(path)
        own: dict[str, dict[str, str]] = {}
        for r in summary:  # the env's own rows have no factor (the grid's are x the cost scale)
            if r["factor"] == "":
                own.setdefault(r["method"], r)
        best = next((r for r in summary if r["recommended"] == "True"), None)
        chosen = [own[reward] for reward in REWARDS]
        if best is not None and best not in chosen:  # another reward, or another temperature
            chosen.append(best)
        for row in chosen:
            flags = [f for f in row["flags"].split(";") if f]
            chance, cells = calibration.chance(int(row["rank"]), float(row["margin"]), flags)
            rows.append(
                {
                    "task": task,
                    "reward": row["method"],
                    "recommended": "yes" if row is best else "",
                    "options": row["options"],
                    "rank": row["rank"],
                    "ranked": row["ranked"],
                    "margin": f"{float(row['margin']):+.3f}",
                    "flags": row["flags"],
                    "chance": f"{chance:.2f}",
                    "bin_cells": str(cells),
                    "base_rate": f"{calibration.base_rate:.2f}",
                    "call": "learns" if chance >= LEARNS_AT else "does not learn",
                }
            )
    return rows


def predict(check: bool) -> int:
    import tempfile

    from seqreward.diagnosis.calibration import load_calibration
    from seqreward.io import write_csv

    calibration = load_calibration("metaworld")
    if calibration is None:
        raise SystemExit("no shipped calibration: fit it first (scripts/calibrate-diagnosis.py)")
    missing = [t for t in TASKS if not (DIAGNOSES / t / "summary.csv").is_file()]
    if missing:
        raise SystemExit(f"no diagnosis of {', '.join(missing)}: run `predict-fifty.py diagnose`")
    rows = prediction_rows({t: DIAGNOSES / t / "summary.csv" for t in TASKS}, calibration)
    if check:
        with tempfile.TemporaryDirectory() as tmp:
            fresh = write_csv(Path(tmp) / PREDICTIONS.name, rows, FIELDS).read_bytes()
        same = PREDICTIONS.is_file() and PREDICTIONS.read_bytes() == fresh
        print(f"{PREDICTIONS.relative_to(REPO)}: {'up to date' if same else 'stale'}")
        return 0 if same else 1
    if any(RECORDS.rglob("summary.json")):
        raise SystemExit(f"{RECORDS} holds runs: the predictions are written before them")
    write_csv(PREDICTIONS, rows, FIELDS)
    print(f"wrote {PREDICTIONS.relative_to(REPO)} ({len(rows)} rows)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="step", required=True)
    sub.add_parser("diagnose", help="each task's diagnosis into docs/diagnosis/fifty/")
    p = sub.add_parser("predict", help="docs/diagnosis/predictions-fifty.csv")
    p.add_argument("--check", action="store_true", help="compare only; exit 1 when stale")
    args = parser.parse_args(argv)
    if args.step == "diagnose":
        diagnose()
        return 0
    return predict(args.check)


if __name__ == "__main__":
    sys.exit(main())
