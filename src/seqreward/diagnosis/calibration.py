"""Will it train? A chance, not a verdict: how often a reward with this diagnosis evidence
trained, at a stated learner budget, in cells whose outcome is known.

A diagnosis row's evidence is the true episode's rank, its margin and the flags
(:mod:`seqreward.diagnosis.core`). A training cell is one such row plus whether the runs of
that reward on that task learned. :func:`fit` turns cells into a :class:`Calibration`: the
share of cells that trained in each evidence bin of :data:`BINS`, shrunk toward the base rate
by :data:`PRIOR_CELLS` pseudo-cells (a bin of 2 cells says little), or a small ridge logistic
model on the same evidence (:func:`evidence_features`). :func:`compare_predictors`
scores it against the trivial predictors by leave-one-task-out (each task's cells predicted by
a fit on the other tasks'), with the hit rate (chance >= 0.5 read as "trains") and the Brier
score (mean squared error of the chance; 0 is perfect, 0.25 is a coin). A calibration ships
(``seqreward diagnose`` prints its chance) with the budget it holds for and whether it beat
the trivial predictors; where it did not, the output says so.

The bins, the features and the shrinkage were fixed before any fit on the project's cells.
Bins, from the least to the most promising evidence (each cell falls in the first that fits):

==================  =================================================================
bin                 evidence
==================  =================================================================
``flagged``         any flag
``not first``       no flag; something failing is paid more than the true episode
``first, narrow``   no flag, the true episode first by a margin below :data:`WIDE_MARGIN`
``first, wide``     no flag, the true episode first by :data:`WIDE_MARGIN` or more
==================  =================================================================
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "BINS",
    "MODELS",
    "Calibration",
    "Cell",
    "best_model",
    "compare_predictors",
    "evidence_bin",
    "evidence_features",
    "fit",
    "fit_logistic",
    "leave_one_task_out",
    "load_calibration",
    "save_calibrations",
]

BINS = ("flagged", "not first", "first, narrow", "first, wide")
MODELS = ("binned", "logistic")
RIDGE = 1.0  # the logistic model's L2 penalty on its non-intercept weights
WIDE_MARGIN = 0.5  # of the spread: the true episode first by half the references' range or more
PRIOR_CELLS = 2.0  # pseudo-cells at the base rate added to each bin
SHIPPED = Path(__file__).with_name("data") / "calibration.json"


@dataclass(frozen=True)
class Cell:
    """One reward on one task, with its diagnosis evidence and its training outcome.

    Attributes:
        env, task, method: where (leave-one-task-out groups by ``(env, task)``).
        rank: the true episode's rank among the ranked references (1: first).
        margin: its margin over the best failing one, as a share of their spread.
        flags: the diagnosis's flags.
        trained: whether the runs learned at the calibration's budget.
    """

    env: str
    task: str
    method: str
    rank: int
    margin: float
    flags: tuple[str, ...]
    trained: bool


def evidence_bin(rank: int, margin: float, flags: Sequence[str]) -> str:
    """The :data:`BINS` entry of one diagnosis row's evidence."""
    if any(flags):
        return "flagged"
    if rank > 1:
        return "not first"
    return "first, wide" if margin >= WIDE_MARGIN else "first, narrow"


def evidence_features(rank: int, margin: float, flags: Sequence[str]) -> np.ndarray:
    """(4,) the logistic model's inputs: 1, the true episode first, its margin when it is first
    (clipped to [-1, 1]), any flag."""
    first = float(rank == 1)
    return np.array([1.0, first, first * float(np.clip(margin, -1.0, 1.0)), float(any(flags))])


def fit_logistic(cells: Sequence[Cell], ridge: float = RIDGE) -> np.ndarray:
    """(4,) weights of :func:`evidence_features` maximising the log-likelihood of the cells'
    outcomes minus ``ridge`` / 2 x the squared non-intercept weights (Newton's method)."""
    x = np.array([evidence_features(c.rank, c.margin, c.flags) for c in cells])
    y = np.array([c.trained for c in cells], dtype=float)
    penalty = ridge * np.diag([0.0, 1.0, 1.0, 1.0])
    weights = np.zeros(x.shape[1])
    for _ in range(100):
        p = 1.0 / (1.0 + np.exp(-x @ weights))
        gradient = x.T @ (p - y) + penalty @ weights
        hessian = x.T @ (x * (p * (1.0 - p))[:, None]) + penalty + 1e-12 * np.eye(len(weights))
        step = np.linalg.solve(hessian, gradient)
        weights -= step
        if np.max(np.abs(step)) < 1e-12:
            break
    return weights


@dataclass(frozen=True)
class Calibration:
    """Per evidence bin, how often such cells trained.

    Attributes:
        budget: the learner budget the outcomes hold for (steps, updates per step, learner).
        cells: training cells fitted on; ``trained``: how many of them trained.
        bins: per bin, ``{"cells": n, "trained": k, "chance": p}`` (``p`` shrunk toward the
            base rate by :data:`PRIOR_CELLS`).
        beats_trivial: whether its leave-one-task-out hit rate and Brier score beat every
            trivial predictor's (:func:`compare_predictors`); None: not compared.
        fitted_on: a line naming the cells' source.
        model: ``binned`` (the chance is the bin's) or ``logistic`` (``weights`` of
            :func:`evidence_features`; the bin gives the cell count beside it).
        weights: the logistic model's (4,) weights (None for ``binned``).
    """

    budget: str
    cells: int
    trained: int
    bins: dict[str, dict[str, float]]
    beats_trivial: bool | None = None
    fitted_on: str = ""
    model: str = "binned"
    weights: list[float] | None = None

    @property
    def base_rate(self) -> float:
        return self.trained / self.cells if self.cells else 0.0

    def chance(self, rank: int, margin: float, flags: Sequence[str]) -> tuple[float, int]:
        """The chance that a reward with this evidence trains, and the cells of its bin."""
        entry = self.bins[evidence_bin(rank, margin, flags)]
        if self.model == "logistic":
            z = float(evidence_features(rank, margin, flags) @ np.asarray(self.weights))
            return 1.0 / (1.0 + np.exp(-z)), int(entry["cells"])
        return float(entry["chance"]), int(entry["cells"])

    def describe(self, rank: int, margin: float, flags: Sequence[str]) -> str:
        """``"trains in ~p of such cells (n cells; base rate b)"`` for the binned model (p is
        the bin's shrunk share), ``"a chance of ~p (a logistic fit on N cells; n in this
        bin; base rate b)"`` for the logistic one, and a warning where the calibration did
        not beat the trivial predictors."""
        chance, n = self.chance(rank, margin, flags)
        rate = f"base rate {self.base_rate:.2f}"
        if self.model == "logistic":
            fitted = f"a logistic fit on {self.cells} cells; {n} in this bin"
            line = f"a chance of ~{chance:.2f} ({fitted}; {rate})"
        else:
            line = f"trains in ~{chance:.2f} of such cells ({n} cells; {rate})"
        if self.beats_trivial is False:
            line += "; this chance did not beat the trivial predictors out of sample"
        return line


#: The key of the calibration fitted on every env's cells: an env without its own uses it.
POOLED = "*"


def save_calibrations(calibrations: dict[str, Calibration], path: str | Path) -> Path:
    """Per env name (and :data:`POOLED`), its calibration, as one JSON file."""
    from seqreward.io import write_json

    return write_json(path, {env: asdict(c) for env, c in calibrations.items()})


def load_calibration(env: str | None = None, path: str | Path | None = None) -> Calibration | None:
    """``env``'s calibration, else the pooled one, from ``path`` (default: the file shipped
    with the package); None where the package ships none. A ``path`` that does not exist is
    a UsageError (a typo is not "no calibration")."""
    if path is not None and not Path(path).is_file():
        from seqreward.errors import UsageError

        raise UsageError(f"no calibration file {path}; fit one with calibrate-diagnosis.py.")
    path = Path(path) if path is not None else SHIPPED
    if not path.is_file():
        return None
    found = json.loads(path.read_text())
    entry = found.get(env) if env is not None else None
    entry = entry or found.get(POOLED)
    return Calibration(**entry) if entry else None


def fit(
    cells: Sequence[Cell], budget: str = "", fitted_on: str = "", model: str = "binned"
) -> Calibration:
    """Per bin, the cells that trained, shrunk toward the base rate of all ``cells``; with
    ``model="logistic"`` also :func:`fit_logistic`'s weights, which then give the chance."""
    if not cells:
        raise ValueError("fit needs at least one training cell.")
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(MODELS)}, got {model!r}.")
    base = float(np.mean([c.trained for c in cells]))
    bins = {}
    for name in BINS:
        mine = [c.trained for c in cells if evidence_bin(c.rank, c.margin, c.flags) == name]
        chance = (sum(mine) + PRIOR_CELLS * base) / (len(mine) + PRIOR_CELLS)
        bins[name] = {"cells": len(mine), "trained": sum(mine), "chance": round(chance, 4)}
    trained = sum(c.trained for c in cells)
    weights = [round(float(w), 6) for w in fit_logistic(cells)] if model == "logistic" else None
    return Calibration(
        budget, len(cells), trained, bins, fitted_on=fitted_on, model=model, weights=weights
    )


#: A predictor: training cells -> (a cell -> its chance of training).
Predictor = Callable[[Sequence[Cell]], Callable[[Cell], float]]


def _calibrated(model: str) -> Predictor:
    def predictor(train: Sequence[Cell]) -> Callable[[Cell], float]:
        calibration = fit(train, model=model)
        return lambda c: calibration.chance(c.rank, c.margin, c.flags)[0]

    return predictor


def _base_rate(train: Sequence[Cell]) -> Callable[[Cell], float]:
    rate = float(np.mean([c.trained for c in train]))
    return lambda c: rate


#: The calibration and what it must beat: "nothing trains", "only ORCA trains" (the Meta-World
#: comparison's pattern), the base rate, and the binary verdict it replaces (rank 1, no flag).
PREDICTORS: dict[str, Predictor] = {
    "calibrated (binned)": _calibrated("binned"),
    "calibrated (logistic)": _calibrated("logistic"),
    "all-no": lambda train: lambda c: 0.0,
    "ORCA-only": lambda train: lambda c: float(c.method == "orca"),
    "base rate": _base_rate,
    "binary verdict": lambda train: lambda c: float(c.rank == 1 and not any(c.flags)),
}
TRIVIAL = ("all-no", "ORCA-only", "base rate")


def leave_one_task_out(cells: Sequence[Cell], predictor: Predictor) -> np.ndarray:
    """(N,) each cell's chance from ``predictor`` fitted on the cells of the other tasks."""
    groups = sorted({(c.env, c.task) for c in cells})
    if len(groups) < 2:
        raise ValueError("leave-one-task-out needs cells of at least two tasks.")
    chances = np.empty(len(cells))
    for group in groups:
        train = [c for c in cells if (c.env, c.task) != group]
        predict = predictor(train)
        for i, cell in enumerate(cells):
            if (cell.env, cell.task) == group:
                chances[i] = predict(cell)
    return chances


def compare_predictors(cells: Sequence[Cell]) -> list[dict[str, Any]]:
    """One row per :data:`PREDICTORS` entry: its leave-one-task-out ``hit_rate`` (a chance of
    0.5 or more read as "trains") and ``brier``, and for each calibrated model whether it beat
    every trivial predictor on both (``beats_trivial``)."""
    outcome = np.array([c.trained for c in cells], dtype=float)
    rows = []
    for name, predictor in PREDICTORS.items():
        chances = leave_one_task_out(cells, predictor)
        rows.append(
            {
                "predictor": name,
                "cells": len(cells),
                "tasks": len({(c.env, c.task) for c in cells}),
                "hit_rate": round(float(np.mean((chances >= 0.5) == (outcome == 1))), 4),
                "brier": round(float(np.mean((chances - outcome) ** 2)), 4),
            }
        )
    trivial = [r for r in rows if r["predictor"] in TRIVIAL]
    for calibrated in rows:
        if calibrated["predictor"].startswith("calibrated"):
            calibrated["beats_trivial"] = all(
                calibrated["hit_rate"] > r["hit_rate"] and calibrated["brier"] < r["brier"]
                for r in trivial
            )
    return rows


def best_model(rows: Sequence[dict[str, Any]]) -> str:
    """The calibrated model of :func:`compare_predictors`' rows with the lowest
    leave-one-task-out Brier score (``binned`` on a tie)."""
    scored = {
        model: next(r["brier"] for r in rows if r["predictor"] == f"calibrated ({model})")
        for model in MODELS
    }
    return min(MODELS, key=lambda m: (scored[m], MODELS.index(m)))
