"""Issue 45's prospective test on eight Meta-World tasks no run has touched: each task's
diagnosis and the predictions, committed together before any of their runs.

    python scripts/predict-fifty.py diagnose          # docs/diagnosis/fifty/<task>/
    python scripts/predict-fifty.py predict           # docs/diagnosis/predictions-fifty.csv
    python scripts/predict-fifty.py predict --check   # compare only; exit 1 when stale
    python scripts/predict-fifty.py score [--check]   # the predictions against the runs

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
``results/metaworld-fifty/``: the predictions come before the runs. Each row's ``trained_as``
names the runs that test it: the reward itself for its own row, ``auto`` (``train --reward
auto``, which trains the recommendation) for the recommended row that is none of them.

``score`` reads the runs under ``results/metaworld-fifty/runs/<task>/<trained_as>/`` (the
``auto`` rows': ``results/metaworld-fifty/auto/runs/<task>/auto/``, a second sweep's folder,
which pools into the report's cells as a sweep of more seeds does) and writes
``docs/diagnosis/prospective-fifty.csv`` (per prediction: each seed's final success steps, the
outcome, the verdict, and a miss's kind) and ``prospective-fifty-summary.csv`` (the calibrated
chance against the trivial predictors on the decided rows: hit rate and Brier score; the
recommendation against the task's trained best; each miss by name). A row **learned** when
its final success steps per episode is above 0 on a majority of its seeds, here both of the
two: the rule of the earlier prospective checks (2 of 3), written before these runs. A miss's
kind: a row called ``learns`` that did not is **the reward fails** where ``env`` learns the
task and **beyond this learner at this budget** where it does not; a row called ``does not
learn`` that learned is **under-called**.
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
SCORE = "final_success_steps"  # a run's summary.json score, success steps per episode
SEEDS = (0, 1)  # each row's runs
AUTO_FOLDER = "auto"  # the --reward auto sweep's own folder (and sweep.json) inside RECORDS
FIELDS = [
    "task",
    "reward",
    "trained_as",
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
            is_own = any(row is own_row for own_row in chosen[: len(REWARDS)])
            flags = [f for f in row["flags"].split(";") if f]
            chance, cells = calibration.chance(int(row["rank"]), float(row["margin"]), flags)
            rows.append(
                {
                    "task": task,
                    "reward": row["method"],
                    "trained_as": row["method"] if is_own else "auto",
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


SCORED = REPO / "docs" / "diagnosis" / "prospective-fifty.csv"
SCORED_SUMMARY = REPO / "docs" / "diagnosis" / "prospective-fifty-summary.csv"


def seed_scores(folder: Path) -> dict[int, float]:
    """``{seed: final success steps}`` of the recorded runs in ``folder`` (``<algo>-seed<k>/``)."""
    import json

    found = {}
    for summary in sorted(folder.glob("*seed*/summary.json")):
        record = json.loads(summary.read_text())
        found[int(record["seed"])] = float(record[SCORE])
    return found


def learned(scores: dict[int, float], seeds: tuple[int, ...]) -> str:
    """``yes`` / ``no`` once every one of ``seeds`` is recorded (above 0 on a majority of
    them), else ``""``; a seed beyond them does not count."""
    if any(seed not in scores for seed in seeds):
        return ""
    return "yes" if sum(scores[seed] > 0 for seed in seeds) > len(seeds) / 2 else "no"


def trained_variant(config: dict[str, Any], auto: bool) -> tuple[str, str]:
    """The reward and options (``RewardVariant``'s method and described options) a run of
    ``config`` (a config.json's ``config``) trains: an ``auto`` run what its diagnosis chose,
    any other the options its config gives the reward (a sweep file without the tuned
    ``per_reward`` values trains another row than the CLI's)."""
    import dataclasses

    from seqreward.diagnosis.core import RewardVariant
    from seqreward.envs.metaworld.run import MetaWorldConfig, reward_options

    if auto:
        options = config["reward_options"]
    else:
        fields = {f.name for f in dataclasses.fields(MetaWorldConfig)}
        run = MetaWorldConfig(**{k: v for k, v in config.items() if k in fields})
        options = reward_options(run, run.reward)
    chose = RewardVariant(config["reward"], options)
    return chose.method, chose.described_options


def check_trained_options(folder: Path, row: dict[str, str]) -> None:
    """Raise unless every recorded run in ``folder`` (its config.json beside its summary)
    trained the predicted row's reward at its options (:func:`trained_variant`)."""
    import json

    for summary in sorted(folder.glob("*seed*/summary.json")):
        saved = summary.with_name("config.json")
        if not saved.is_file():
            raise SystemExit(f"{summary.parent}: a run without its config.json is not scored")
        config = json.loads(saved.read_text())["config"]
        method, options = trained_variant(config, row["trained_as"] == "auto")
        if (method, options) != (row["reward"], row["options"]):
            raise SystemExit(
                f"{saved}: trained {method} ({options}), not the "
                f"predicted {row['reward']} ({row['options']}); its runs test another row"
            )


def score_rows(
    predictions: list[dict[str, str]], records: Path, seeds: tuple[int, ...] = SEEDS
) -> list[dict]:
    """Each prediction beside its runs (``records/runs/<task>/<trained_as>/``, ``auto`` rows'
    under ``records/auto/``): every seed's
    score, the outcome (their mean), ``learned``, the verdict, ``env``'s outcome on the task and
    a miss's kind; empty where a run is missing."""
    rows = []
    for p in predictions:
        root = records / AUTO_FOLDER if p["trained_as"] == "auto" else records
        folder = root / "runs" / p["task"] / p["trained_as"]
        check_trained_options(folder, p)
        scores = seed_scores(folder)
        outcome = learned(scores, seeds)
        env = learned(seed_scores(records / "runs" / p["task"] / "env"), seeds)
        called = p["call"] == "learns"
        verdict = "" if not outcome else "hit" if called == (outcome == "yes") else "miss"
        kind = ""
        if verdict == "miss" and not called:
            kind = "under-called"
        elif verdict == "miss":
            kind = {
                "yes": "the reward fails (env learns the task)",
                "no": "beyond this learner at this budget (env does not learn it either)",
                "": "pending: env's runs",
            }[env]
        rows.append(
            {
                "task": p["task"],
                "reward": p["reward"],
                "trained_as": p["trained_as"],
                "options": p["options"],
                "recommended": p["recommended"],
                "chance": p["chance"],
                "base_rate": p["base_rate"],
                "call": p["call"],
                "seeds": f"{sum(k in scores for k in seeds)} of {len(seeds)}",
                "per_seed": ", ".join(f"{scores[k]:.1f}" if k in scores else "-" for k in seeds),
                "outcome": f"{sum(scores[k] for k in seeds) / len(seeds):.3f}" if outcome else "",
                "low": f"{min(scores[k] for k in seeds):.3f}" if outcome else "",
                "high": f"{max(scores[k] for k in seeds):.3f}" if outcome else "",
                "learned": outcome,
                "env_learned": env,
                "verdict": verdict,
                "kind": kind,
            }
        )
    return rows


def _seed_range(row: dict) -> str:
    """``5.000 [4.000, 6.000]``: a scored row's outcome and its seeds' range."""
    return f"{row['outcome']} [{row['low']}, {row['high']}]"


def score_summary(rows: list[dict], predictions: list[dict] | None = None) -> list[dict]:
    """One row per predictor on the decided rows (the calibrated chance, all-no, ORCA-only,
    the calibration's base rate and, given the ``predictions`` the rows were scored from, the
    binary verdict the chance replaced: learns when the reward ranks the true reference first
    with no flag, its call as its chance): hit rate (a chance of 0.5 or more read as "learns") and
    Brier score, the calibrated row naming each of its misses; the last row counts the tasks
    whose recommendation is the trained best or reaches the best row's lowest seed, and names
    each decided task's recommendation beside its best row."""
    done = [r for r in rows if r["verdict"]]
    truth = [float(r["learned"] == "yes") for r in done]
    calls = {  # the calibrated call as committed (made on the unrounded chance)
        "calibrated": [float(r["call"] == "learns") for r in done],
    }
    chances = {
        "calibrated": [float(r["chance"]) for r in done],
        "all-no": [0.0 for _ in done],
        "ORCA-only": [float(r["reward"] == "orca") for r in done],
        "base rate": [float(r["base_rate"]) for r in done],
    }
    if predictions is not None:
        evidence = {(p["task"], p["reward"], p["trained_as"]): p for p in predictions}
        binary = (evidence[r["task"], r["reward"], r["trained_as"]] for r in done)
        chances["binary verdict"] = [float(p["rank"] == "1" and not p["flags"]) for p in binary]
    misses = [
        f"{r['task']} {r['reward']} ({r['options']}; called {r['call']} at {r['chance']}, "
        f"outcome {r['outcome']}: {r['kind']})"
        for r in done
        if r["verdict"] == "miss"
    ]
    out = []
    for name, chance in chances.items():
        called = calls.get(name, [float(c >= LEARNS_AT) for c in chance])
        hits = sum(c == t for c, t in zip(called, truth, strict=True))
        brier = sum((c - t) ** 2 for c, t in zip(chance, truth, strict=True))
        out.append(
            {
                "predictor": name,
                "rows": len(rows),
                "decided": len(done),
                "hits": hits,
                "hit_rate": f"{hits / len(done):.3f}" if done else "",
                "brier": f"{brier / len(done):.4f}" if done else "",
                "detail": "misses: " + ("; ".join(misses) or "none")
                if name == "calibrated" and done
                else "",
            }
        )
    tasks = sorted({r["task"] for r in rows})
    decided_tasks, best_or_tied, verdicts = 0, 0, []
    for task in tasks:
        mine = [r for r in rows if r["task"] == task]
        chosen = [r for r in mine if r["recommended"] == "yes"]
        if not chosen or not all(r["verdict"] for r in mine):
            continue
        decided_tasks += 1
        best = max(mine, key=lambda r: float(r["outcome"]))
        pick = chosen[0]
        tied = float(pick["high"]) >= float(best["low"])
        best_or_tied += tied
        verdict = "the best" if pick is best else "tied" if tied else "behind"
        line = f"{task} {pick['reward']} ({pick['options']}) {_seed_range(pick)}: {verdict}"
        if pick is not best:
            line += f" (best {best['reward']} {_seed_range(best)})"
        verdicts.append(line)
    out.append(
        {
            "predictor": "recommendation",
            "rows": len(tasks),
            "decided": decided_tasks,
            "hits": best_or_tied,
            "hit_rate": f"{best_or_tied / decided_tasks:.3f}" if decided_tasks else "",
            "brier": "",
            "detail": "; ".join(verdicts) or "none decided yet",
        }
    )
    return out


def score(check: bool) -> int:
    """Write (or, with ``check``, compare) the scored predictions and their summary."""
    import tempfile

    from seqreward.io import read_csv_rows, write_csv

    if not PREDICTIONS.is_file():
        raise SystemExit(f"no {PREDICTIONS.relative_to(REPO)}: run `predict-fifty.py predict`")
    predictions = read_csv_rows(PREDICTIONS)
    rows = score_rows(predictions, RECORDS)
    outputs = {SCORED: rows, SCORED_SUMMARY: score_summary(rows, predictions)}
    stale = []
    with tempfile.TemporaryDirectory() as tmp:
        for path, table in outputs.items():
            fresh = write_csv(Path(tmp) / path.name, table, list(table[0])).read_bytes()
            if not path.is_file() or path.read_bytes() != fresh:
                stale.append(path)
    if check:
        for path in stale:
            print(f"stale: {path.relative_to(REPO)} (run scripts/predict-fifty.py score)")
        return 1 if stale else 0
    for path, table in outputs.items():
        write_csv(path, table, list(table[0]))
        print(f"wrote {path.relative_to(REPO)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="step", required=True)
    sub.add_parser("diagnose", help="each task's diagnosis into docs/diagnosis/fifty/")
    p = sub.add_parser("predict", help="docs/diagnosis/predictions-fifty.csv")
    p.add_argument("--check", action="store_true", help="compare only; exit 1 when stale")
    q = sub.add_parser("score", help="the predictions against results/metaworld-fifty/")
    q.add_argument("--check", action="store_true", help="compare only; exit 1 when stale")
    args = parser.parse_args(argv)
    if args.step == "diagnose":
        diagnose()
        return 0
    if args.step == "score":
        return score(args.check)
    return predict(args.check)


if __name__ == "__main__":
    sys.exit(main())
