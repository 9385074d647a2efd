"""Hold the diagnosis against every run this project has trained.

Two stages, kept apart so that the diagnosis provably sees no training record:

1. ``scores`` (MuJoCo episodes; a few minutes): for every cell (env, task, reward, temperature)
   of the committed sweep files in ``experiments/``, the diagnosis of exactly that reward, from
   the sweep file's config alone (``seqreward diagnose``'s env mode: Meta-World's reference
   policies, nav's walkable paths, the humanoid's demo-only references at its episode
   length). Writes ``docs/diagnosis/scores.csv``. It opens nothing under ``results/``
   (``tests/test_validation.py`` proves it).
2. ``validate`` (seconds): joins the scores with each cell's trained outcome, read from the
   runs' ``summary.json`` under ``results/``, and writes ``docs/diagnosis/validation.csv`` (one
   row per cell) and ``docs/diagnosis/validation_summary.csv`` (per env: Spearman's rank
   correlation between the margin and the outcome, the 2x2 table of predicted-learnable
   against learned, the (sweep, task) groups whose recommended cell is the trained best or
   reaches the best cell's lowest seed), and ``docs/diagnosis/prospective-metaworld.csv``: the
   Meta-World predictions committed before the six new tasks' runs beside every seed as it
   lands and the verdict once a task x reward's three are in, with
   ``docs/diagnosis/prospective-summary.csv`` (decided, hits, each miss by name). ``--check``
   compares instead of writing.

    python scripts/validate-diagnosis.py scores
    python scripts/validate-diagnosis.py validate [--check]

A cell is **predicted learnable** when its reward ranks the true reference first with no
flag. A cell **learned** when its score (Meta-World: success steps per episode; nav and the
humanoid: ordered success) at the final evaluation is above the env's floor (0; the
humanoid: its still-standing floor) on a majority of its seeds.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
OUT = REPO / "docs" / "diagnosis"
SWEEPS = {  # sweep file -> (its records under results/, the score a cell is judged by)
    "metaworld-cpu": "final_success_steps",
    "metaworld-aligned": "final_success_steps",
    "metaworld-aligned-orca-tau": "final_success_steps",
    "metaworld-tuning": "final_success_steps",
    "metaworld-tuning-sdtw": "final_success_steps",
    "metaworld-tuning-tot": "final_success_steps",
    "metaworld-tuning-nearest": "final_success_steps",
    "metaworld-nearest": "final_success_steps",  # scored before its runs (issue 36)
    "metaworld-aligned-nearest": "final_success_steps",
    "nav": "final_success",
    "humanoid-cpu": "final_success",
}
SCORE_FIELDS = [
    "sweep",
    "env",
    "task",
    "method",
    "temperature",
    "options",
    "rank",
    "ranked",
    "margin",
    "flags",
    "predicted",
    "recommended",
]


def _cells(sweep_name: str) -> dict[tuple, list]:
    """(task, method, options as JSON) -> the sweep's runs of that cell (one per seed)."""
    from seqreward.experiments.sweep import load_sweep

    sweep = load_sweep(REPO / "experiments" / f"{sweep_name}.yaml")
    cells: dict[tuple, list] = defaultdict(list)
    for run in sweep.runs(records_dir(sweep_name)):
        key = (run.task, run.reward, json.dumps(_cell_options(run.config), sort_keys=True))
        cells[key].append(run)
    return cells


def records_dir(sweep_name: str) -> Path:
    """Where a sweep file's runs are recorded: the ``--out`` its header names (a tuning sweep
    may write into another's folder, e.g. ``results/metaworld-tuning/temporal-ot``)."""
    from seqreward.experiments.sweep import records_folder

    named = records_folder(REPO / "experiments" / f"{sweep_name}.yaml")
    if named is None:
        raise SystemExit(f"experiments/{sweep_name}.yaml names no --out: add it to its header")
    return REPO / named


def _cell_options(config) -> dict:
    """What tells a cell's reward apart within its sweep: its reward options and temperature."""
    shown = {"reward_options": dict(getattr(config, "reward_options", {}) or {})}
    if hasattr(config, "tau_reward"):
        shown["tau_reward"] = config.tau_reward
    return shown


def _label(method: str, options: str) -> str:
    """A cell's reward settings as ``key=value`` pairs (``default``: none set); Meta-World's
    ``tau_reward`` only where the method uses it (not TemporalOT's release reward)."""
    from seqreward.rewards import METHODS

    given = json.loads(options)
    pairs = {**given.get("reward_options", {})}
    if "tau_reward" in given and (method == "orca" or not METHODS[method].release):
        pairs["tau_reward"] = given["tau_reward"]
    return (
        ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in pairs.items())
        or "default"
    )


def _setup(env: str, config):
    """The env's diagnosis inputs for a config (its registry entry's ``diagnosis`` hook):
    (demo, distance, references, the config's own reward)."""
    from seqreward.registry import get_env

    setup = get_env(env).diagnosis(config, (1, 2, 3, 4, 5), (), False)
    (variant,) = [v for v in setup.variants if v.method == config.reward]
    return setup.demo, setup.distance, setup.references, variant


def scores(sweeps=tuple(SWEEPS)) -> list[dict]:
    """Stage 1: the diagnosis of every cell of ``sweeps``, from the sweep files alone."""
    from tqdm import tqdm

    from seqreward.diagnosis import diagnose

    rows = []
    for sweep_name in sweeps:
        cells = _cells(sweep_name)
        by_task: dict[str, list] = defaultdict(list)
        for key, runs in cells.items():
            by_task[key[0]].append((key, runs[0].config))
        for members in tqdm(by_task.values(), desc=sweep_name):
            env = cells[members[0][0]][0].env
            shared = None
            for (task_, method, options), config in members:
                if shared is None:
                    demo, distance, refs, variant = _setup(env, config)
                    shared = (demo, distance, refs)
                else:
                    variant = _setup_variant(env, config)
                demo, distance, refs = shared
                (summary,) = diagnose(demo, distance, refs, variants=[variant]).summary
                rows.append(
                    {
                        "sweep": sweep_name,
                        "env": env,
                        "task": task_,
                        "method": method,
                        "temperature": _label(method, options),
                        "options": options,
                        "rank": summary["rank"],
                        "ranked": summary["ranked"],
                        "margin": f"{summary['margin']:+.3f}",
                        "flags": summary["flags"],
                        "predicted": "learnable"
                        if summary["rank"] == 1 and not summary["flags"]
                        else "not learnable",
                        "recommended": "",
                    }
                )
    _mark_recommended(rows)
    return rows


def _setup_variant(env: str, config):
    """The variant of a cell whose env references were already made for its task (the
    references depend on the task and demo only, never on the reward)."""
    from seqreward.diagnosis import RewardVariant
    from seqreward.registry import get_env

    module = sys.modules[get_env(env).module]
    if env == "metaworld":
        return RewardVariant(config.reward, module.reward_options(config, config.reward))
    return RewardVariant(config.reward, dict(module.sequence_reward_fn(config).options))


def _mark_recommended(rows: list[dict]) -> None:
    """In each (sweep, task), the cell the diagnosis recommends: first, unflagged, widest
    margin (none when no cell qualifies)."""
    groups: dict[tuple, list] = defaultdict(list)
    for row in rows:
        groups[(row["sweep"], row["task"])].append(row)
    for members in groups.values():
        fine = [r for r in members if r["predicted"] == "learnable"]
        if fine:
            max(fine, key=lambda r: float(r["margin"]))["recommended"] = "yes"


def _outcome(runs, score: str) -> dict:
    """The cell's trained outcome, or {} until every one of its seeds is recorded."""
    values, floors = [], []
    for run in runs:
        path = run.path / "summary.json"
        if not path.is_file():
            return {}
        summary = json.loads(path.read_text())
        values.append(float(summary[score]))
        floors.append(float(summary.get("still_standing_floor", 0.0) or 0.0))
    above = sum(v > f for v, f in zip(values, floors, strict=True))
    return {
        "seeds": len(values),
        "outcome": float(np.mean(values)),
        "outcome_low": float(np.min(values)),
        "outcome_high": float(np.max(values)),
        "floor": float(np.mean(floors)),
        "learned": "yes" if above > len(values) / 2 else "no",
    }


def validate(score_rows: list[dict]) -> tuple[list[dict], list[dict]]:
    """Stage 2: each scored cell beside its trained outcome, and the per-env summaries."""
    runs_of = {}
    for sweep_name in SWEEPS:
        for key, runs in _cells(sweep_name).items():
            runs_of[(sweep_name, *key)] = runs
    rows = []
    for row in score_rows:
        key = (row["sweep"], row["task"], row["method"], row["options"])
        found = _outcome(runs_of[key], SWEEPS[row["sweep"]])
        if not found:
            continue  # not all of its seeds trained yet
        predicted = row["predicted"] == "learnable"
        learned = found["learned"] == "yes"
        if predicted == learned:
            verdict = "hit"
        elif predicted:
            verdict = "miss: predicted learnable, not learned"
        else:
            verdict = "miss: learned, predicted not learnable"
        rows.append(
            {
                **{k: row[k] for k in ("sweep", "env", "task", "method", "temperature")},
                "rank": row["rank"],
                "margin": row["margin"],
                "flags": row["flags"],
                "predicted": row["predicted"],
                "recommended": row["recommended"],
                "seeds": found["seeds"],
                "outcome": f"{found['outcome']:.3f}",
                "outcome_range": f"{found['outcome_low']:.3f}-{found['outcome_high']:.3f}",
                "floor": f"{found['floor']:.3f}",
                "learned": found["learned"],
                "verdict": verdict,
            }
        )
    groups = {
        env: [r for r in rows if r["env"] == env] for env in dict.fromkeys(r["env"] for r in rows)
    }
    new_tasks = [r for r in rows if r["sweep"] == "metaworld-cpu" and r["task"] in _new_tasks()]
    if new_tasks:  # the prospective check's six tasks alone (their diagnosis, not the audit's)
        groups["metaworld, six new tasks"] = new_tasks
    summary = [_summary(label, mine) for label, mine in groups.items()]
    return rows, summary


def _new_tasks() -> set[str]:
    """The six Meta-World tasks whose predictions were committed before their runs."""
    return {row["task"] for row in _read(OUT / "predictions-metaworld.csv")}


def _summary(label: str, mine: list[dict]) -> dict:
    """One summary row of validated cells: hits, Spearman's rank correlation between the
    margin and the outcome, the 2x2 table, and the (sweep, task) groups whose recommended
    cell is the trained best or reaches the best cell's lowest seed."""
    from scipy.stats import spearmanr

    margins = [float(r["margin"]) for r in mine]
    outcomes = [float(r["outcome"]) for r in mine]
    rho = spearmanr(margins, outcomes).statistic if len(set(outcomes)) > 1 else float("nan")
    table = defaultdict(int)
    for r in mine:
        table[(r["predicted"], r["learned"])] += 1
    groups = defaultdict(list)
    for r in mine:
        groups[(r["sweep"], r["task"])].append(r)
    recommended_ok, with_recommendation = 0, 0
    for members in groups.values():
        chosen = [r for r in members if r["recommended"] == "yes"]
        if not chosen:
            continue
        with_recommendation += 1
        best = max(members, key=lambda r: float(r["outcome"]))
        low = float(best["outcome_range"].split("-")[0])
        if float(chosen[0]["outcome_range"].split("-")[1]) >= low:
            recommended_ok += 1
    return {
        "env": label,
        "cells": len(mine),
        "hits": sum(r["verdict"] == "hit" for r in mine),
        "spearman_margin_outcome": f"{rho:.2f}",
        "predicted_learned": table[("learnable", "yes")],
        "predicted_not_learned": table[("learnable", "no")],
        "not_predicted_learned": table[("not learnable", "yes")],
        "not_predicted_not_learned": table[("not learnable", "no")],
        "groups": len(groups),
        "groups_with_recommendation": with_recommendation,
        "recommended_best_or_overlapping": recommended_ok,
    }


def prospective() -> list[dict]:
    """The committed Meta-World predictions (``predictions-metaworld.csv``, written before the
    six new tasks' runs) beside each task x reward's runs: every recorded seed's score as it
    lands (``per_seed``, ``-`` where not yet), and the outcome, ``learned`` and the verdict once
    all three are in."""
    score = SWEEPS["metaworld-cpu"]
    runs_of = {(key[0], key[1]): runs for key, runs in _cells("metaworld-cpu").items()}
    rows = []
    for row in _read(OUT / "predictions-metaworld.csv"):
        runs = sorted(runs_of[(row["task"], row["reward"])], key=lambda run: run.seed)
        recorded = [_recorded_score(run, score) for run in runs]
        found = _outcome(runs, score)
        learned = found.get("learned", "")
        predicted = row["prediction"] == "learns"
        rows.append(
            {
                "task": row["task"],
                "reward": row["reward"],
                "expert_rank": row["expert_rank"],
                "expert_margin": row["expert_margin"],
                "prediction": row["prediction"],
                "seeds": f"{sum(v is not None for v in recorded)} of {len(runs)}",
                "per_seed": ", ".join("-" if v is None else f"{v:.1f}" for v in recorded),
                "outcome": f"{found['outcome']:.3f}" if found else "",
                "learned": learned,
                "verdict": ""
                if not found
                else "hit"
                if predicted == (learned == "yes")
                else "miss",
            }
        )
    return rows


def _recorded_score(run, score: str) -> float | None:
    path = run.path / "summary.json"
    return float(json.loads(path.read_text())[score]) if path.is_file() else None


def prospective_summary(rows: list[dict]) -> list[dict]:
    """One row: how many of the committed predictions are decided, right, and which missed."""
    done = [r for r in rows if r["verdict"]]
    misses = [
        f"{r['task']} {r['reward']} (predicted {r['prediction']}, outcome {r['outcome']})"
        for r in done
        if r["verdict"] == "miss"
    ]
    return [
        {
            "predictions": len(rows),
            "decided": len(done),
            "hits": len(done) - len(misses),
            "pending": len(rows) - len(done),
            "misses": "; ".join(misses) or "none",
        }
    ]


def _csv_text(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def _read(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stage", choices=["scores", "validate"])
    parser.add_argument("--check", action="store_true", help="compare with the committed CSVs")
    parser.add_argument(
        "--sweeps",
        nargs="+",
        choices=list(SWEEPS),
        default=None,
        help="scores: score only these sweeps' cells, keeping the other rows of scores.csv",
    )
    args = parser.parse_args()
    from seqreward.io import write_text

    if args.stage == "scores":
        rows = scores(args.sweeps or tuple(SWEEPS))
        if args.sweeps:  # merge: the other sweeps' rows as committed, in SWEEPS order
            kept = [r for r in _read(OUT / "scores.csv") if r["sweep"] not in args.sweeps]
            order = list(SWEEPS)
            rows = sorted([*kept, *rows], key=lambda r: order.index(r["sweep"]))
            for row in rows:
                row["recommended"] = ""
            _mark_recommended(rows)
        write_text(OUT / "scores.csv", _csv_text(rows))
        print(f"wrote {OUT / 'scores.csv'}")
        return 0
    rows, summary = validate(_read(OUT / "scores.csv"))
    ahead = prospective()
    outputs = {
        OUT / "validation.csv": _csv_text(rows),
        OUT / "validation_summary.csv": _csv_text(summary),
        OUT / "prospective-metaworld.csv": _csv_text(ahead),
        OUT / "prospective-summary.csv": _csv_text(prospective_summary(ahead)),
    }
    stale = [p for p, text in outputs.items() if not p.is_file() or p.read_text() != text]
    if args.check:
        for path in stale:
            print(f"stale: {path.relative_to(REPO)} (run scripts/validate-diagnosis.py validate)")
        return 1 if stale else 0
    for path, text in outputs.items():
        write_text(path, text)
        print(f"wrote {path.relative_to(REPO)}")
    print(_csv_text(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
