"""Fit the diagnosis's "will it train" chance on the validation cells, score it against the
trivial predictors, and ship it.

Reads the validation cells (``docs/diagnosis/validation.csv``, from ``validate-diagnosis.py
validate``: each cell's rank, margin, flags and whether its runs learned). Per env with at
least ``--min-cells`` cells, and pooled over every env, it scores each predictor of
:data:`seqreward.diagnosis.calibration.PREDICTORS` by leave-one-task-out, and fits on all the
cells the calibrated model (binned or logistic) with the better leave-one-task-out Brier.
Writes ``docs/diagnosis/calibration.csv`` (one row per scope and predictor: hit rate and Brier
score) and the package's ``src/seqreward/diagnosis/data/calibration.json`` (per scope: the
model, bins, base rate, the budget it holds for, whether it beat the trivial predictors).
``--check`` compares instead of writing.

    python scripts/calibrate-diagnosis.py --budget metaworld="150k agent steps, ..." [--check]
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from dataclasses import asdict, replace
from pathlib import Path

from seqreward.diagnosis.calibration import (
    POOLED,
    SHIPPED,
    Cell,
    best_model,
    compare_predictors,
    fit,
)

REPO = Path(__file__).resolve().parents[1]
CELLS = REPO / "docs" / "diagnosis" / "validation.csv"
TABLE = REPO / "docs" / "diagnosis" / "calibration.csv"
FIELDS = ["scope", "predictor", "cells", "tasks", "hit_rate", "brier", "beats_trivial"]


def read_cells(path: Path) -> list[Cell]:
    """The validation rows as training cells (one per env, task and reward)."""
    cells = []
    for row in csv.DictReader(path.open()):
        cells.append(
            Cell(
                env=row["env"],
                task=row["task"],
                method=row["method"],
                rank=int(row["rank"]),
                margin=float(row["margin"]),
                flags=tuple(f for f in row["flags"].split(";") if f),
                trained=row["learned"] == "yes",
            )
        )
    return cells


def calibrate(cells: list[Cell], budgets: dict[str, str], min_cells: int):
    """``(table rows, {scope: Calibration})`` for each env with ``min_cells`` cells, and pooled."""
    scopes = {env: [c for c in cells if c.env == env] for env in sorted({c.env for c in cells})}
    scopes = {env: mine for env, mine in scopes.items() if len(mine) >= min_cells}
    scopes[POOLED] = cells
    rows, calibrations = [], {}
    for scope, mine in scopes.items():
        compared = compare_predictors(mine)
        rows += [{"scope": scope, **r} for r in compared]
        budget = budgets.get(scope) or "; ".join(f"{e}: {b}" for e, b in sorted(budgets.items()))
        model = best_model(compared)  # the calibrated model that cross-validates best
        calibration = fit(mine, budget, f"{len(mine)} cells of {CELLS.name}", model=model)
        chosen = next(r for r in compared if r["predictor"] == f"calibrated ({model})")
        calibrations[scope] = replace(calibration, beats_trivial=chosen["beats_trivial"])
    return rows, calibrations


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=Path, default=CELLS, help="validation cells (CSV)")
    parser.add_argument(
        "--budget",
        action="append",
        default=[],
        metavar="ENV=TEXT",
        help="the learner budget an env's outcomes hold for (repeat per env)",
    )
    parser.add_argument("--min-cells", type=int, default=20, help="cells for an env's own fit")
    parser.add_argument("--table", type=Path, default=TABLE)
    parser.add_argument("--shipped", type=Path, default=SHIPPED)
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    budgets = dict(entry.split("=", 1) for entry in args.budget)
    cells = read_cells(args.cells)
    missing = sorted({c.env for c in cells} - set(budgets))
    if missing:
        parser.error(f"--budget missing for {', '.join(missing)}: say what their runs trained")
    rows, calibrations = calibrate(cells, budgets, args.min_cells)
    text = io.StringIO()
    writer = csv.DictWriter(text, FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: r.get(k, "") for k in FIELDS} for r in rows)
    shipped = json.dumps({s: asdict(c) for s, c in calibrations.items()}, indent=2) + "\n"
    if args.check:
        stale = [
            str(p)
            for p, want in ((args.table, text.getvalue()), (args.shipped, shipped))
            if not p.is_file() or p.read_text() != want
        ]
        if stale:
            print("stale: " + ", ".join(stale), file=sys.stderr)
            return 1
        return 0
    from seqreward.diagnosis.calibration import save_calibrations
    from seqreward.io import write_text

    write_text(args.table, text.getvalue())
    save_calibrations(calibrations, args.shipped)
    print(text.getvalue(), end="")
    print(f"wrote {args.table}, {args.shipped}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
