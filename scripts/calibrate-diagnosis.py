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

The budget is read, not typed: each cell's sweep file (``experiments/<sweep>.yaml``) gives its
agent steps, updates per step, learner and seeds. An env's calibration holds for one budget,
the one most of its cells trained at; the cells of any other budget (Meta-World's 100k-step,
one-seed tuning sweeps) are left out, and the script says which.

    python scripts/calibrate-diagnosis.py [--check]
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from collections.abc import Callable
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
EXPERIMENTS = REPO / "experiments"
TABLE = REPO / "docs" / "diagnosis" / "calibration.csv"
FIELDS = ["scope", "predictor", "cells", "tasks", "hit_rate", "brier", "beats_trivial"]


def read_cells(path: Path) -> list[tuple[Cell, str]]:
    """The validation rows as training cells (one per env, task and reward), each with the
    sweep file that trained it."""
    cells = []
    for row in csv.DictReader(path.open()):
        cell = Cell(
            env=row["env"],
            task=row["task"],
            method=row["method"],
            rank=int(row["rank"]),
            margin=float(row["margin"]),
            flags=tuple(f for f in row["flags"].split(";") if f),
            trained=row["learned"] == "yes",
        )
        cells.append((cell, row["sweep"]))
    return cells


def sweep_budget(sweep_name: str, experiments: Path = EXPERIMENTS) -> str:
    """The learner budget of a sweep file's runs, in words: agent steps, updates per agent
    step (off-policy learners), the learner, and the seeds a cell's outcome is judged on."""
    import tempfile

    from seqreward.experiments.sweep import load_sweep

    sweep = load_sweep(experiments / f"{sweep_name}.yaml")
    with tempfile.TemporaryDirectory() as out:
        config = sweep.runs(out)[0].config
    parts = [f"{config.steps / 1000:g}k agent steps"]
    if getattr(config, "updates_per_step", None) is not None:
        parts.append(f"{config.updates_per_step:g} updates per step")
    algo = getattr(config, "algo", None) or (sweep.algos[0] if sweep.algos else None)
    if algo:
        parts.append(str(algo))
    parts.append(f"{len(sweep.seeds)} seed{'' if len(sweep.seeds) == 1 else 's'}")
    return ", ".join(parts)


def at_one_budget(
    cells: list[tuple[Cell, str]], budget_of: Callable[[str], str]
) -> tuple[list[Cell], dict[str, str], list[str]]:
    """Per env, the cells of the budget most of its cells trained at: ``(cells, {env: budget},
    lines naming what was left out)``."""
    from collections import Counter

    budgets = {sweep: budget_of(sweep) for sweep in sorted({s for _, s in cells})}
    kept, chosen, left_out = [], {}, []
    for env in sorted({c.env for c, _ in cells}):
        mine = [(c, budgets[s]) for c, s in cells if c.env == env]
        chosen[env] = Counter(b for _, b in mine).most_common(1)[0][0]
        kept += [c for c, b in mine if b == chosen[env]]
        other = Counter(s for c, s in cells if c.env == env and budgets[s] != chosen[env])
        left_out += [
            f"{env}: {n} cells of {sweep} left out ({budgets[sweep]}, not {chosen[env]})"
            for sweep, n in sorted(other.items())
        ]
    return kept, chosen, left_out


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
        "--experiments", type=Path, default=EXPERIMENTS, help="the cells' sweep files"
    )
    parser.add_argument("--min-cells", type=int, default=20, help="cells for an env's own fit")
    parser.add_argument("--table", type=Path, default=TABLE)
    parser.add_argument("--shipped", type=Path, default=SHIPPED)
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    args = parser.parse_args(argv)
    cells, budgets, left_out = at_one_budget(
        read_cells(args.cells), lambda sweep: sweep_budget(sweep, args.experiments)
    )
    for line in left_out:
        print(line, file=sys.stderr)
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
