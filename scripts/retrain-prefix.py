#!/usr/bin/env python3
"""Retrain a recorded run's first steps from scratch and compare its evaluations with the record.

    MUJOCO_GL=egl .venv/bin/python scripts/retrain-prefix.py RUN_DIR --steps N --out DIR

A determinism audit: the record's config, seed and the code of this checkout, trained to N
steps (late evaluations off, so the evaluations up to N fall where the record's did), give the
record's metrics rows to the bit when the training path is deterministic and the record ran
uninterrupted on a machine like this one. Prints each evaluation as the same or not; exit 1
when any differs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from seqreward.io import read_csv_rows
from seqreward.registry import get_env
from seqreward.training.resume import resume_config

WALL = ("wall_seconds", "steps_per_second")


def main(argv: list[str] | None = None) -> int:
    """Run the command line; ``argv``: its arguments (default ``sys.argv[1:]``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run directory (config.json, metrics.csv)")
    parser.add_argument("--steps", type=int, required=True, help="agent steps to retrain")
    parser.add_argument("--out", type=Path, required=True, help="where the retrained run goes")
    args = parser.parse_args(argv)
    record = json.loads((args.run / "config.json").read_text())
    spec = get_env(record["env"], record.get("env_module"))
    config = resume_config(spec.run_class, args.run, args.steps)
    if any(f.name == "late_evals" for f in dataclasses.fields(config)):
        config = dataclasses.replace(config, late_evals=0)
    spec.run_class(config, args.out, progress=True).run()

    def rows(path: Path) -> dict[int, dict[str, str]]:
        found = read_csv_rows(path / "metrics.csv")
        return {int(r["step"]): {k: v for k, v in r.items() if k not in WALL} for r in found}

    retrained, recorded = rows(args.out), rows(args.run)
    differ = 0
    for step, row in retrained.items():
        if step not in recorded:
            verdict = "not in the record (evaluated at other steps: another version's run?)"
        else:
            verdict = "same" if recorded[step] == row else "differs"
        differ += verdict != "same"
        print(f"step {step}: {verdict}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
