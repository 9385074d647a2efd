"""Row builder of a tuning sweep's table: each method's chosen value of the field it tuned."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from seqreward.experiments.sweep import nearest_sweep_file

from .reported import Row, read_sweep


def tuning_rows(
    sweep: str | Path,
    score: str,
    tie: str,
    prefer: Mapping[str, Any] | None = None,
    prefer_method: Mapping[str, Any] | None = None,
    digits: int = 2,
) -> list[Row]:
    """A tuning sweep's choice: one row per (method, value of its tuned field), the mean over
    its runs of ``score`` and of ``tie`` (``summary.csv`` columns, e.g. ``final_success_steps``
    and ``last3_success_steps``), and ``chosen`` on each method's best value (highest ``score``,
    then highest ``tie``). On a full tie the value ``prefer`` names for that field (shown as in
    the table, e.g. ``{"tau_reward": "0.1", "reward_options": "eps=0.01"}``: the untuned
    defaults) wins, else the first value listed; ``prefer_method`` names a method's value
    instead (``{"sdtw+": "gamma=0.1"}``: a choice made by other evidence, e.g. an audit, that the
    table's ``why`` column then names).

    The tuned field of a run is its sweep's ``grid`` (the nearest ``sweep.json`` above it: a
    sweep written inside the tuning folder may tune another field, e.g. one reward's own
    option); a ``reward_options`` value is shown as ``key=value``. Runs pool over tasks and
    seeds; methods come in the sweep file's order, then fields by name, values in the grid's.
    """
    report = read_sweep(sweep)
    if report is None or not report.runs:
        return []
    root = report.path
    cells: dict[tuple[str, str, str], list[tuple[float, float]]] = {}
    place: dict[tuple[str, str, str], int] = {}  # a value's place in its grid
    for run in report.runs:
        path = root / run["path"]
        sweep_file = nearest_sweep_file(path, root)
        grid = (json.loads(sweep_file.read_text()).get("grid") or {}) if sweep_file else {}
        config = json.loads((path / "config.json").read_text())["config"]
        for name, values in grid.items():
            value = config.get(name)
            if value not in values:
                continue
            key = (run["reward"], name, _tuned_value(value))
            place[key] = values.index(value)
            cells.setdefault(key, []).append((float(run[score]), float(run[tie])))
    fmt = f"{{:.{digits}f}}"
    best: dict[str, tuple[float, float]] = {}
    means = {}
    for key, found in cells.items():
        mean = tuple(sum(v) / len(v) for v in zip(*found, strict=True))
        means[key] = mean
        best[key[0]] = max(best.get(key[0], mean), mean)
    preferred = {str(k): str(v) for k, v in (prefer or {}).items()}
    by_method = {str(k): str(v) for k, v in (prefer_method or {}).items()}
    rows = []
    for method in report.in_sweep_order(dict.fromkeys(k[0] for k in cells)):
        keys = sorted((k for k in cells if k[0] == method), key=lambda k: (k[1], place[k]))
        tied = [k for k in keys if means[k] == best[method]]
        why = "best" if len(tied) == 1 else "tie: first listed"
        pick = tied[0]
        for k in tied if len(tied) > 1 else []:
            if by_method.get(method) == k[2]:
                pick, why = k, "tie: named for this method"
                break
            if preferred.get(k[1]) == k[2] and why == "tie: first listed":
                pick, why = k, "tie: the default"
        for key in keys:
            rows.append(
                {
                    "method": method,
                    "tuned": key[1],
                    "value": key[2],
                    score: fmt.format(means[key][0]),
                    tie: fmt.format(means[key][1]),
                    "runs": str(len(cells[key])),
                    "chosen": "yes" if key == pick else "",
                    "why": why if key == pick else "",
                }
            )
    return rows


def _tuned_value(value: Any) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k}={v}" for k, v in value.items())
    return str(value)


__all__ = ["tuning_rows"]
