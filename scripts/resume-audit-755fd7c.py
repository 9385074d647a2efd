#!/usr/bin/env python3
"""Replay a humanoid record as a run resumed once: train to --first steps, resume to --steps.

    cd A_CHECKOUT_OF_755fd7c && MUJOCO_GL=egl .venv/bin/python \\
        /path/to/scripts/resume-audit-755fd7c.py RUN_DIR --first 40320 --steps 60480 --out DIR

For the 500k humanoid records, which were trained by commit 755fd7c (its API: HumanoidConfig,
train_humanoid): that code reseeded the envs on a resume only, so a run resumed from a
checkpoint leaves the uninterrupted trajectory there (later code reseeds at every checkpoint,
resumed or not, so the two agree). Prints, per evaluation, whether the replay equals the
record (wall time left out); exit 1 when any differs.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
from pathlib import Path

from seqreward.training.humanoid import HumanoidConfig, train_humanoid  # 755fd7c's layout

WALL = {"wall_seconds", "steps_per_second"}


def rows(run: Path) -> dict[int, dict[str, str]]:
    with (run / "metrics.csv").open() as handle:
        found = csv.DictReader(handle)
        return {int(r["step"]): {k: v for k, v in r.items() if k not in WALL} for r in found}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a recorded run directory")
    parser.add_argument("--first", type=int, required=True, help="steps before the resume")
    parser.add_argument("--steps", type=int, required=True, help="steps after it")
    parser.add_argument("--out", type=Path, required=True, help="where the replay goes")
    args = parser.parse_args()
    recorded = json.loads((args.run / "config.json").read_text())["config"]
    known = {f.name for f in dataclasses.fields(HumanoidConfig)}
    # late evaluations off, so the evaluations up to --steps fall where the record's did
    fields = {k: v for k, v in recorded.items() if k in known}
    config = HumanoidConfig(**{**fields, "steps": args.first, "late_evals": 0})
    train_humanoid(config, args.out, progress=False)
    train_humanoid(dataclasses.replace(config, steps=args.steps), args.out, resume=True)
    replay, record = rows(args.out), rows(args.run)
    differ = 0
    for step, row in replay.items():
        same = record.get(step) == row
        differ += not same
        print(f"step {step}: {'same' if same else 'differs'}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
