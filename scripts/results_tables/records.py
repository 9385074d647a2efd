"""Row builders of single-run records, encoder evaluations and reward fidelity: the JSON and CSV
files a training run, ``seqreward encoder eval`` or ``seqreward encoder fidelity`` wrote,
copied into a folder."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seqreward.io import read_csv_rows

from .reported import Row, interval


def _algo_label(algo: str) -> str:
    """``sac`` -> ``SAC``; ``crossq<width>`` -> ``CrossQ (critic <width>)``."""
    if algo.startswith("crossq"):
        return f"CrossQ (critic {algo.removeprefix('crossq')})"
    return algo.upper()


def run_record_rows(records: str | Path) -> list[Row]:
    """One row per single-run record ``<task>_<reward>_<algo>-seed<k>.summary.json`` in
    ``records`` (a training run's ``summary.json``, renamed), in name order.

    ``<reward>`` may carry suffixes (``-visual``, ``-confidence``); ``<algo>`` is ``sac``,
    ``ppo``, ... or ``crossq<critic width>``.
    """
    rows = []
    for path in sorted(Path(records).glob("*.summary.json")):
        task, reward, algo_seed = path.name.removesuffix(".summary.json").split("_")
        s = json.loads(path.read_text())
        floor = s.get("still_standing_floor")
        rows.append(
            {
                "task": task,
                "reward": reward,
                "algo": _algo_label(algo_seed.split("-seed")[0]),
                "steps": f"{round(s['steps'] / 1000)}k",
                "final success": f"{s['final_success']:.2f}",
                "best success": f"{s['best_success']:.2f}",
                "floor": "-" if floor is None else f"{floor:.1f}",
                "final torso height": f"{s['final_torso_height']:.2f}",
                "env steps/s": f"{s['steps_per_second']:.0f}",
            }
        )
    return rows


def record_curve_rows(
    records: str | Path,
    runs: Mapping[str, str],
    label: str = "run",
    every: int = 20_000,
    until: int = 200_000,
    within: int = 1_000,
) -> list[Row]:
    """Learning curves of named single-run records side by side: one row per record.

    ``runs``: record name (``<name>.metrics.csv`` and ``<name>.summary.json`` in ``records``) ->
    its row's cell in the first column, ``label``. Then the success at every ``every`` steps up
    to ``until`` (the evaluation in ``[k, k + within)`` steps, "-" without one), the run's env
    steps/s and its share of time spent computing rewards. No rows until every record exists.
    """
    records = Path(records)
    rows = []
    for name, cell in runs.items():
        if not (records / f"{name}.metrics.csv").is_file():
            return []
        metrics = read_csv_rows(records / f"{name}.metrics.csv")
        summary = json.loads((records / f"{name}.summary.json").read_text())
        row = {label: cell}
        for k in range(every, until + 1, every):
            hit = [m for m in metrics if k <= int(m["step"]) < k + within]
            row[f"{k // 1000}k"] = f"{float(hit[0]['success']):.2f}" if hit else "-"
        row["env steps/s"] = f"{summary['steps_per_second']:.0f}"
        row["reward share"] = f"{100 * summary['reward_share']:.2f}%"
        rows.append(row)
    return rows


def _error_cell(evaluation: Mapping[str, Any], key: str) -> str:
    """A mean error with its CI over test rollouts when the eval JSON has one (newer evals)."""
    low, high = evaluation.get(f"{key}_ci", ("", ""))
    return interval(str(evaluation[key]), str(low), str(high))


def encoder_rows(folder: str | Path, encoders: Sequence[Mapping[str, str]]) -> list[Row]:
    """An encoder comparison from ``seqreward encoder eval --out`` JSONs in ``folder``.

    ``encoders``: one mapping per row: ``encoder``, ``trained on`` and ``evaluated on`` (the
    row's first three cells, as given), ``eval`` (the eval JSON's file name) and optionally
    ``metrics`` (the training ``metrics.csv``, renamed, whose last ``seconds`` is the train time)
    with ``training`` (how it was trained, beside the time). Rows whose JSON is missing are left
    out.
    """
    folder = Path(folder)
    rows = []
    for entry in encoders:
        if not (folder / entry["eval"]).is_file():
            continue
        e = json.loads((folder / entry["eval"]).read_text())
        train_time = "-"
        if entry.get("metrics") and (folder / entry["metrics"]).is_file():
            seconds = float(read_csv_rows(folder / entry["metrics"])[-1]["seconds"])
            train_time = f"{seconds:,.0f} s ({entry['training']})"
        threads = int(e["threads"])
        rows.append(
            {
                "encoder": entry["encoder"],
                "trained on": entry["trained on"],
                "evaluated on": entry["evaluated on"],
                "test / fallen frames": f"{e['test_frames']} / {e['fallen_frames']}"
                + (f" ({e['test_rollouts']} test rollouts)" if "test_rollouts" in e else ""),
                "all geoms (cm)": _error_cell(e, "mean_geom_error_cm"),
                "arm geoms (cm)": _error_cell(e, "mean_arm_error_cm"),
                "arms: depth / image plane (cm)": (
                    f"{e['mean_arm_depth_error_cm']:.2f} / {e['mean_arm_image_plane_error_cm']:.2f}"
                    if "mean_arm_depth_error_cm" in e
                    else "-"
                ),
                "OOD AUROC": f"{e['ood_auroc']:.3f}",
                "train time": train_time,
                "encode frames/s": f"{e['frames_per_second']:,.0f} "
                f"({'bf16' if e.get('bf16') else 'fp32'}, "
                f"{threads} thread{'s' if threads > 1 else ''})",
            }
        )
    return rows


def fidelity_rows(
    folder: str | Path,
    runs: Mapping[str, Mapping[str, str]],
    rewards: Sequence[Mapping[str, str]],
    subsets: Sequence[str] = ("standing", "fell", "all"),
) -> list[Row]:
    """Mean Spearman correlation of visual- and state-distance rewards, per reward, encoder and
    subset of rollouts, from ``seqreward encoder fidelity --out`` summaries in ``folder``.

    ``runs``: summary JSON file name -> ``encoder`` (its label), ``rollouts_csv`` (the
    per-rollout CSV of the same rollouts, whose ``fell`` column counts the falls) and
    ``rollouts`` (what the rollouts are); missing JSONs are left out. ``rewards``: one mapping
    per reward row: ``reward`` and ``uncertainty`` (its labels), ``method`` and ``mode`` (the
    summary's key parts, ``spearman_<method>_<mode>_<subset>_mean``). One column per subset.
    """
    folder = Path(folder)
    found = []  # (encoder, rollouts label, summary) of each fidelity run on disk, read once
    for name, run in runs.items():
        if not (folder / name).is_file():
            continue
        fell = {
            r["rollout"]: r["fell"] == "True" for r in read_csv_rows(folder / run["rollouts_csv"])
        }
        falls = sum(fell.values())
        label = f"{run['rollouts']} ({len(fell) - falls} standing, {falls} fall)"
        found.append((run["encoder"], label, json.loads((folder / name).read_text())))
    rows = []
    for reward in rewards:
        for encoder, label, summary in found:
            row = {"reward": reward["reward"], "uncertainty": reward["uncertainty"]}
            row |= {"encoder": encoder, "rollouts": label}
            for subset in subsets:
                key = f"spearman_{reward['method']}_{reward['mode']}_{subset}_mean"
                row[subset] = f"{summary[key]:.3f}"
            rows.append(row)
    return rows


def json_column_rows(
    folder: str | Path,
    runs: Mapping[str, str],
    columns: Mapping[str, str],
    label: str = "run",
    digits: int = 3,
    min_rows: int = 1,
) -> list[Row]:
    """One row per JSON file in ``folder``, one column per number in it.

    ``runs``: file name -> its row's cell in the first column, ``label`` (missing files are left
    out); ``columns``: column -> the JSON key, printed with ``digits`` decimals. No rows while
    fewer than ``min_rows`` files exist (a comparison needs two).
    """
    folder = Path(folder)
    rows = []
    for name, cell in runs.items():
        if not (folder / name).is_file():
            continue
        summary = json.loads((folder / name).read_text())
        rows.append({label: cell} | {c: f"{summary[k]:.{digits}f}" for c, k in columns.items()})
    return rows if len(rows) >= min_rows else []


__all__ = [
    "encoder_rows",
    "fidelity_rows",
    "json_column_rows",
    "record_curve_rows",
    "run_record_rows",
]
