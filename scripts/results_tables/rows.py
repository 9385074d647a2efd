"""Row builders of the repository's results tables: summaries of sweeps and run records.

Every builder takes the directories it reads (a sweep written by ``seqreward sweep`` and
``seqreward report``, a folder of run records, a folder of encoder evaluations) and the labels,
scores and reference numbers it prints as arguments, and returns the rows of one CSV (a list of
dicts, ``column -> cell``, cells already formatted), or no rows while its records do not exist
yet. :data:`results_tables.BUILDERS` names them for the table file (docs/tables.yaml);
claims checked on a sweep are in :mod:`results_tables.claims`.

A sweep directory holds the report's ``per_task.csv`` (one row per score x task x method: the
seed mean with its 95% bootstrap CI), ``aggregate.csv`` (per score x method: the IQM over tasks x
seeds and P(reference > method), rliable's CIs), ``summary.csv`` (one row per run, with the run's
``path`` inside the sweep) and ``sweep.json`` (the sweep file). ``reference`` is the method the
report compared the others with (``seqreward report --reference``; its column in
``aggregate.csv`` is ``p_<reference>_better``).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqreward.experiments.sweep import nearest_sweep_file
from seqreward.io import read_csv_rows

Row = dict[str, str]


def interval(value: str, low: str, high: str) -> str:
    """``"0.50 [0.33, 0.67]"`` from a value and its CI bounds as a report writes them (strings);
    just the value when ``low`` is empty (no CI)."""
    return f"{float(value):.2f}" + (f" [{float(low):.2f}, {float(high):.2f}]" if low else "")


# --------------------------------------------------------------------------------------------
# Sweeps
# --------------------------------------------------------------------------------------------


@dataclass
class Sweep:
    """A reported sweep directory, its CSVs read once.

    Attributes: ``path`` the directory; ``config`` its ``sweep.json`` ({} without one); ``runs``
    the rows of ``summary.csv`` (the runs the report saw); ``per_task`` and ``aggregate`` the rows
    of ``per_task.csv`` and ``aggregate.csv`` (every score; [] without the file).
    """

    path: Path
    config: dict[str, Any]
    runs: list[Row]
    per_task: list[Row]
    aggregate: list[Row] = field(default_factory=list)

    @property
    def tasks(self) -> list[str]:
        """The tasks in the order the report lists them."""
        return list(dict.fromkeys(r["task"] for r in self.per_task))

    def in_sweep_order(self, methods: Iterable[str]) -> list[str]:
        """``methods`` in the order of the sweep file's ``rewards`` (unknown ones last)."""
        order = self.config.get("rewards", [])
        return sorted(methods, key=lambda m: order.index(m) if m in order else len(order))

    def cells(self, score: str) -> dict[tuple[str, str], Row]:
        """``per_task.csv``'s rows of ``score``: (task, method) -> row, in the report's order."""
        return {(r["task"], r["method"]): r for r in self.per_task if r["score"] == score}

    def aggregates(self, score: str) -> dict[str, Row]:
        """``aggregate.csv``'s rows of ``score``: method -> row, in the sweep file's order."""
        rows = {r["method"]: r for r in self.aggregate if r["score"] == score}
        return {m: rows[m] for m in self.in_sweep_order(rows)}


def read_sweep(path: str | Path) -> Sweep | None:
    """The reported sweep at ``path`` (a directory), or None before its report
    (no ``per_task.csv``)."""
    path = Path(path)
    if not (path / "per_task.csv").is_file():
        return None
    config = (
        json.loads((path / "sweep.json").read_text()) if (path / "sweep.json").is_file() else {}
    )
    runs = read_csv_rows(path / "summary.csv") if (path / "summary.csv").is_file() else []
    aggregate = read_csv_rows(path / "aggregate.csv") if (path / "aggregate.csv").is_file() else []
    # the report writes a floor column only for an env that declares one (Meta-World does not)
    per_task = [{"floor": "", **row} for row in read_csv_rows(path / "per_task.csv")]
    return Sweep(path, config, runs, per_task, aggregate)


def p_better(row: Row, reference: str) -> str:
    """P(reference > method) with its CI, or "-" where the report has none."""
    p = row.get(f"p_{reference}_better", "")
    return interval(p, row["p_low"], row["p_high"]) if p else "-"


def method_rows(
    sweep: str | Path,
    score: str = "final_success",
    soft_optimum: str | Path | None = None,
    alpha: float | None = None,
    iqm_column: str = "IQM [95% CI]",
    reference: str = "sdtw+",
) -> list[Row]:
    """One row per method of ``sweep``, with three columns per task and the aggregate.

    Per task: the seed mean of ``score`` with its 95% bootstrap CI, how many seeds end at 1.0
    (``score`` in ``summary.csv``), and, with ``soft_optimum``, the ``greedy_success`` of the
    method's soft-optimal policy at ``alpha`` (default: the sweep file's ``ent_coef``) from the
    CSV at ``soft_optimum``, a path in which ``{task}`` stands for the task ("-" without one).
    Then the IQM over tasks x seeds (column ``iqm_column``) and P(``reference`` > method), with
    rliable's CIs. Methods in the sweep file's order.
    """
    report = read_sweep(sweep)
    if report is None:
        return []
    cells = report.cells(score)
    aggregate = report.aggregates(score)
    tasks = list(dict.fromkeys(task for task, _ in cells))
    methods = report.in_sweep_order(dict.fromkeys(method for _, method in cells))
    if alpha is None:
        alpha = report.config.get("ent_coef")

    rows = []
    for method in methods:
        row = {"method": method}
        for task in tasks:
            cell = cells[(task, method)]
            finals = [
                float(r[score]) for r in report.runs if r["task"] == task and r["reward"] == method
            ]
            row[f"{task}: mean [95% CI]"] = interval(cell["mean"], cell["ci_low"], cell["ci_high"])
            row[f"{task}: seeds at 1.0"] = f"{sum(f == 1.0 for f in finals)}/{len(finals)}"
            if soft_optimum is not None:
                audit = Path(str(soft_optimum).replace("{task}", task))
                predicted = [
                    r["greedy_success"]
                    for r in (read_csv_rows(audit) if audit.is_file() else [])
                    if r["method"] == method and alpha is not None and float(r["alpha"]) == alpha
                ]
                row[f"{task}: soft optimum"] = f"{float(predicted[0]):.2f}" if predicted else "-"
        agg = aggregate[method]
        row[iqm_column] = interval(agg["iqm"], agg["iqm_low"], agg["iqm_high"])
        row[f"P({reference.upper()} > method)"] = p_better(agg, reference)
        rows.append(row)
    return rows


def task_rows(
    sweep: str | Path,
    score: str = "final_success",
    iqm_label: str = "IQM",
    paper: Mapping[str, Any] | None = None,
    reference: str = "sdtw+",
    published: Mapping[str, Any] | None = None,
    mean_label: str | None = None,
    methods: Sequence[str] | None = None,
) -> list[Row]:
    """One row per task of ``sweep``, one column per method (the sweep file's order; with
    ``methods``, only those: e.g. a comparison's own rewards, not a baseline run on some of its
    tasks in a folder of its own, whose IQM would be over fewer tasks), then the aggregate rows.

    A task's cell: the seed mean of ``score`` with its 95% bootstrap CI and the seed count
    (``"0.75 [0.50, 1.00] (n=2)"``, "-" where the method has no such score); its ``floor``: the
    standing floor when one is shared by the task's runs, else "-" (no ``floor`` column when no
    task has one). With ``published`` (``{"label": ..., "tasks": {task: {method: number}}}``),
    each listed task's row is followed by a row ``"<task>, <label>"`` of those numbers (two
    decimals; "-" for the methods it lacks). With ``mean_label``, a row of the mean over tasks
    of the seed means (a method missing a task: "-"), then with ``published`` a row
    ``"<mean_label>, <label>"`` of the published numbers' mean over the same tasks. Then a row
    labelled ``iqm_label`` (IQM over tasks x seeds), a row of P(``reference`` > method), both
    with rliable's CIs, and with ``paper`` (``{"label": ..., "values": {method: cell},
    "otherwise": cell}``) a row of published aggregates, ``otherwise`` for the methods it lacks.
    The columns are the same for every score (methods with any score).
    """
    report = read_sweep(sweep)
    if report is None:
        return []
    cells = report.cells(score)
    aggregate = report.aggregates(score)
    shown = methods
    methods = report.in_sweep_order(dict.fromkeys(r["method"] for r in report.per_task))
    if shown is not None:
        methods = [m for m in methods if m in shown]

    tasks = report.tasks
    published_tasks = published["tasks"] if published else {}

    def numbers_row(label: str, values: Mapping[str, Any]) -> Row:
        def cell(value: Any) -> str:
            return f"{value:.2f}" if isinstance(value, int | float) else str(value)

        return {"task": label, **{m: cell(values[m]) if m in values else "-" for m in methods}}

    def mean_over_tasks(values: Mapping[str, Mapping[str, Any]]) -> dict[str, str]:
        means = {}
        for method in methods:
            per_task = [values.get(task, {}).get(method) for task in tasks]
            if all(v is not None and v != "" for v in per_task):
                means[method] = f"{sum(float(v) for v in per_task) / len(tasks):.2f}"
        return means

    rows = []
    floors_shown = False
    for task in tasks:
        row = {"task": task}
        for method in methods:
            cell = cells.get((task, method))
            row[method] = (
                f"{interval(cell['mean'], cell['ci_low'], cell['ci_high'])} (n={cell['n_seeds']})"
                if cell
                else "-"
            )
        floors = {c["floor"] for (t, _), c in cells.items() if t == task and c["floor"]}
        row["floor"] = f"{float(floors.pop()):.1f}" if len(floors) == 1 else "-"
        floors_shown |= row["floor"] != "-"
        rows.append(row)
        if task in published_tasks:
            rows.append(numbers_row(f"{task}, {published['label']}", published_tasks[task]))
    if mean_label:
        seed_means = {
            task: {m: c["mean"] for (t, m), c in cells.items() if t == task} for task in tasks
        }
        rows.append(numbers_row(mean_label, mean_over_tasks(seed_means)))
        if published:
            label = f"{mean_label}, {published['label']}"
            rows.append(numbers_row(label, mean_over_tasks(published_tasks)))
    iqm = {"task": iqm_label}
    better = {"task": f"P({reference.upper()} > method)"}
    for method in methods:
        agg = aggregate.get(method)
        iqm[method] = interval(agg["iqm"], agg["iqm_low"], agg["iqm_high"]) if agg else "-"
        better[method] = p_better(agg, reference) if agg else "-"
    rows += [iqm, better]
    if paper:
        values = {m: paper["values"].get(m, paper.get("otherwise", "-")) for m in methods}
        rows.append(numbers_row(paper["label"], values))
    if not floors_shown:
        return [{k: v for k, v in row.items() if k != "floor"} for row in rows]
    return [{**row, "floor": row.get("floor", "")} for row in rows]


def score_rows(sweep: str | Path, scores: Mapping[str, str], digits: int = 2) -> list[Row]:
    """One row per (task, method) of ``sweep``, one column per score: the seed mean of each
    ``scores`` key (a ``per_task.csv`` score) with its 95% bootstrap CI, under the column name
    it maps to; then the seed count and the task's standing floor ("-" where none).

    ``{"final_success": "success", "final_ends_standing": "ends standing"}`` gives
    ``task | method | success | ends standing | seeds | floor``.
    """
    report = read_sweep(sweep)
    if report is None:
        return []
    cells = {score: report.cells(score) for score in scores}
    methods = report.in_sweep_order(dict.fromkeys(r["method"] for r in report.per_task))
    fmt = f"{{:.{digits}f}}"
    rows = []
    for task in report.tasks:
        for method in methods:
            found = [cells[s].get((task, method)) for s in scores]
            if not any(found):
                continue
            row = {"task": task, "method": method}
            for column, cell in zip(scores.values(), found, strict=True):
                row[column] = (
                    f"{fmt.format(float(cell['mean']))} [{fmt.format(float(cell['ci_low']))}, "
                    f"{fmt.format(float(cell['ci_high']))}]"
                    if cell
                    else "-"
                )
            first = next(c for c in found if c)
            row["seeds"] = first["n_seeds"]
            row["floor"] = f"{float(first['floor']):.1f}" if first["floor"] else "-"
            rows.append(row)
    return rows


def score_matrices(
    runs: Sequence[tuple[str, Row]],
    tasks: Sequence[str],
    scores: Sequence[str],
    methods: Sequence[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """Per score, per method with a run on every one of ``tasks``: the (k, tasks) matrix of its
    runs' summaries (``runs``: (method, summary.csv row) pairs), the first ``k`` seeds of each
    task, ``k`` its smallest seed count; methods in ``methods``' order (default: the runs')."""
    import numpy as np

    found = dict.fromkeys(method for method, _ in runs)
    listed = [m for m in methods if m in found] if methods is not None else list(found)
    matrices: dict[str, dict[str, Any]] = {score: {} for score in scores}
    for method in listed:
        by_task = {
            t: sorted(
                (r for m, r in runs if (m, r["task"]) == (method, t)),
                key=lambda r: int(r["seed"]),
            )
            for t in tasks
        }
        k = min(len(v) for v in by_task.values())
        if k == 0:
            continue
        for score in scores:
            columns = [[float(r[score]) for r in by_task[t][:k]] for t in tasks]
            matrices[score][method] = np.array(columns).T  # (k, tasks)
    return matrices


def budget_rows(
    sweeps: Sequence[Mapping[str, Any]],
    tasks: Sequence[str],
    scores: Mapping[str, str],
    reference: str = "sdtw+",
    methods: Sequence[str] | None = None,
    reps: int = 2000,
    label_column: str = "steps",
    by_setting: bool = False,
) -> list[Row]:
    """One row per (budget, method): the same tasks of several sweeps (e.g. one at 100k steps,
    one at 500k, or one on misaligned demos and one on aligned), each method's IQM over
    ``tasks`` x seeds of every ``scores`` key (a run summary's score -> its column) and
    P(``reference`` > method) on the first score, with rliable's stratified-bootstrap 95% CIs,
    computed here from the runs' summaries (no CI where a method, or the reference for P, has
    one seed per task: "(1 seed)").

    ``sweeps``: one mapping per budget, in row order: ``sweep`` (a reported directory, or a
    list of them pooled, e.g. a comparison and its control; unreported ones are left out) and
    ``label`` (the row's first cell, e.g. ``100k``, in the column named ``label_column``), and
    optionally its own ``tasks`` (the same sweep on four tasks and on ten, say). A
    method is listed where it has a run on every task; per task its first ``k`` seeds count,
    ``k`` its smallest seed count. ``methods``: only these, in this order (default: all, in
    the order the runs list them). ``by_setting``: a run's method is its reward and, where its
    report setting is more than the algorithm, what the setting adds (``orca (tau_reward=1.0)``),
    so the values of a sweep's ``grid`` are rows of their own beside the rewards of another sweep
    pooled with it.
    """
    import numpy as np

    from seqreward.evaluation.statistics import improvement_estimates, iqm_estimates

    def method_of(run: Row) -> str:
        setting, algo = run.get("setting", ""), run.get("algo", "")
        if not by_setting or setting in ("", algo):
            return run["reward"]
        return f"{run['reward']} {setting.removeprefix(algo).strip()}"

    def fmt(estimate: tuple[float, float, float]) -> str:
        point, low, high = estimate
        return f"{point:.2f}" + (f" [{low:.2f}, {high:.2f}]" if np.isfinite(low) else " (1 seed)")

    rows = []
    for entry in sweeps:
        paths = entry["sweep"] if isinstance(entry["sweep"], list) else [entry["sweep"]]
        reports = [r for r in map(read_sweep, paths) if r is not None]
        if not reports:
            continue
        entry_tasks = entry.get("tasks", tasks)
        runs = [
            (method_of(r), r) for report in reports for r in report.runs if r["task"] in entry_tasks
        ]
        matrices = score_matrices(runs, entry_tasks, list(scores), methods)
        first = next(iter(scores))
        iqm = {score: iqm_estimates(matrices[score], reps=reps) for score in scores}
        better = (
            improvement_estimates(matrices[first], reference, reps=reps)
            if reference in matrices[first]
            else {}
        )
        for method in matrices[first]:
            row = {
                label_column: entry["label"],
                "method": method,
                "seeds per task": str(matrices[first][method].shape[0]),
            }
            for score, column in scores.items():
                row[column] = fmt(iqm[score][method])
            if method not in better:
                row[f"P({reference} > method)"] = "-"
            elif min(len(matrices[first][m]) for m in (method, reference)) < 2:
                # a bootstrap of one run is that run: no interval, whatever the other side has
                row[f"P({reference} > method)"] = f"{better[method][0]:.2f} (1 seed)"
            else:
                row[f"P({reference} > method)"] = fmt(better[method])
            rows.append(row)
    return rows


def seed_budget_rows(sweep: str | Path, reference: str = "sdtw+") -> list[Row]:
    """Seeds per task at which the IQM gap reference - method would leave its 95% CI, if real.

    The gap's CI half-width is taken as sqrt(h_ref^2 + h_method^2) from the two IQM CIs of final
    success at today's ``n`` seeds per task (the fewer of the two methods' seeds, as the
    aggregate used), shrinking like 1/sqrt(n): the gap clears it at ``n * (half-width / |gap|)^2``
    seeds. An estimate for planning, not a power analysis.
    """
    report = read_sweep(sweep)
    if report is None:
        return []
    aggregate = report.aggregates("final_success")
    if reference not in aggregate or not aggregate[reference]["iqm_low"]:
        return []

    def half(row: Row) -> float:
        return (float(row["iqm_high"]) - float(row["iqm_low"])) / 2

    ref = aggregate[reference]
    rows = []
    for method, row in aggregate.items():
        if method == reference:
            continue
        n = min(int(ref["runs_per_task"]), int(row["runs_per_task"]))
        gap = float(ref["iqm"]) - float(row["iqm"])
        width = (half(ref) ** 2 + half(row) ** 2) ** 0.5
        needed = n * (width / abs(gap)) ** 2 if gap else float("inf")
        rows.append(
            {
                "method": method,
                f"IQM gap {reference.upper()} - method": f"{gap:+.2f}",
                "seeds per task now": str(n),
                "gap CI half-width now": f"{width:.2f}",
                "seeds per task to separate": (
                    f"{max(n, round(needed))}" if needed < 1000 else "> 1000"
                ),
            }
        )
    return rows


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


def policy_audit_rows(audit: str | Path, tasks: Sequence[str]) -> list[Row]:
    """One row per audited reward, one column per task: the scripted expert's rank among the
    reference policies and its margin over the best other one (``seqreward audit metaworld
    --out`` summaries; ``audit`` is a path in which ``{task}`` stands for the task). Tasks
    without an audit are left out; rewards come in the first audit's order."""
    found = {}
    for task in tasks:
        path = Path(str(audit).replace("{task}", task)) / "audit_summary.csv"
        if path.is_file():
            found[task] = {r["reward"]: r for r in read_csv_rows(path)}
    if not found:
        return []
    rewards = list(dict.fromkeys(k for by_reward in found.values() for k in by_reward))
    rows = []
    for reward in rewards:
        row = {"reward": reward}
        for task, by_reward in found.items():
            cell = by_reward.get(reward)
            row[task] = (
                f"{cell['expert rank'].split(' of ')[0]} ({cell['expert margin']})" if cell else "-"
            )
        rows.append(row)
    return rows


def policy_return_rows(audit: str | Path) -> list[Row]:
    """One row per reference policy of one ``seqreward audit metaworld --out`` folder, one
    column per reward: the policy's rank under that reward and, in brackets, its return scaled
    to the reward's range over the policies (1: the best-paid policy, 0: the worst); the
    policy's success steps beside its name. Policies in the first reward's rank order; none
    before the audit is written."""
    from seqreward.envs.metaworld.policy_audit import scaled_returns

    path = Path(audit) / "audit.csv"
    if not path.is_file():
        return []
    rows_in = read_csv_rows(path)
    rewards = list(dict.fromkeys(r["reward"] for r in rows_in))
    by_reward = {
        reward: {r["policy"]: r for r in rows_in if r["reward"] == reward} for reward in rewards
    }
    scaled = {
        reward: scaled_returns({p: float(r["mean_return"]) for p, r in policies.items()})
        for reward, policies in by_reward.items()
    }
    rows = []
    for policy in by_reward[rewards[0]]:
        row = {
            "policy": policy,
            "success steps": f"{float(by_reward[rewards[0]][policy]['success']):.1f}",
        }
        for reward, policies in by_reward.items():
            row[reward] = f"{policies[policy]['rank']} ({scaled[reward][policy]:.2f})"
        rows.append(row)
    return rows


def miss_kind_rows(
    validation: str | Path, audits: Sequence[Mapping[str, Any]], sweep: str = "metaworld-cpu"
) -> list[Row]:
    """Which kind each of the diagnosis's "predicted learnable, not learned" misses is, where
    an audit with learned policies exists: one row per such miss of ``sweep`` in the
    validation CSV (``scripts/validate-diagnosis.py validate``) whose task has an audit folder
    in ``audits`` (``{"task": ..., "audit": folder}`` each: a ``seqreward audit metaworld
    --policy-runs`` output, scored with the sweep's rewards and temperatures).

    Read under the missed reward, returns scaled to its range over the audit's policies: when
    a learned policy that fails (0 success steps at the audit's placements) is paid as much as
    the scripted expert or more, *the diagnosis was wrong*: its references miss a failing
    policy its reward prefers to the task. Otherwise, when the reward's own learned policy
    (``learned: <reward> ... seed N``) is paid less than the expert, *the learner missed* an
    optimum the diagnosis saw. Neither (the audit has no learned policy of the reward's own):
    "not audited", instead of a guess.
    """
    from seqreward.envs.metaworld.policy_audit import scaled_returns

    folders = {entry["task"]: Path(entry["audit"]) for entry in audits}
    rows = []
    for cell in read_csv_rows(Path(validation)):
        if cell["sweep"] != sweep or cell["verdict"] != "miss: predicted learnable, not learned":
            continue
        folder = folders.get(cell["task"])
        if folder is None or not (folder / "audit.csv").is_file():
            continue
        method = cell["method"]
        # a reward's label in the audit is its name and the options it sets: "orca (tau=0.3)"
        audit = [
            r for r in read_csv_rows(folder / "audit.csv") if r["reward"].split(" (")[0] == method
        ]
        if not audit:
            raise ValueError(
                f"{folder}/audit.csv scores no {method} reward; re-run `seqreward audit "
                f"metaworld --task {cell['task']}` with {method} in --methods."
            )
        scaled = scaled_returns({r["policy"]: float(r["mean_return"]) for r in audit})
        success = {r["policy"]: float(r["success"]) for r in audit}
        expert = scaled["scripted expert"]
        # and a learned policy's its run's: "learned: orca seed 1", "learned: sdtw+ (gamma=0.1)
        # seed 1"
        own = next(
            (
                p
                for p in scaled
                if p.startswith((f"learned: {method} seed", f"learned: {method} ("))
            ),
            None,
        )
        failing = [p for p in scaled if p.startswith("learned: ") and success[p] == 0]
        best_failing = max(failing, key=scaled.__getitem__, default=None)
        row = {
            "task": cell["task"],
            "method": method,
            "diagnosis margin": cell["margin"],
            "outcome": cell["outcome"],
            "expert (scaled)": f"{expert:.2f}",
            "own learned policy (scaled, success steps)": (
                f"{own.removeprefix('learned: ')}: {scaled[own]:.2f}, {success[own]:.1f}"
                if own
                else "-"
            ),
            "best-paid failing learned policy (scaled)": (
                f"{best_failing.removeprefix('learned: ')}: {scaled[best_failing]:.2f}"
                if best_failing
                else "-"
            ),
        }
        if best_failing is not None and scaled[best_failing] >= expert:
            row["kind"] = "diagnosis wrong: a failing policy is paid as much as the expert or more"
        elif own is not None and scaled[own] < expert:
            row["kind"] = "learner missed: the expert is paid more than the learner's policy"
        else:
            row["kind"] = "not audited (no learned policy of this reward's in the audit)"
        rows.append(row)
    return rows


def _success_at(run: Path, step: int) -> float | None:
    """A run's ordered success at its first evaluation at or past ``step`` (None: none yet)."""
    if not (run / "metrics.csv").is_file():
        return None
    for row in read_csv_rows(run / "metrics.csv"):
        if int(row["step"]) >= step:
            return float(row["success"])
    return None


def sweep_cell_rows(
    sweeps: Sequence[Mapping[str, Any]], budget: int, goal: float = 0.9
) -> list[Row]:
    """One row per (task, method) of several sweeps side by side, grouped by task.

    ``sweeps``: one mapping per sweep, in row order: ``sweep`` (its directory), ``label`` (a
    method's reward cell reads ``"<method> (<label>)"``), optionally ``methods`` (only these of
    the sweep's methods) and ``names`` (method -> its reward cell instead). The first sweep must
    be reported (else no rows) and its tasks are the only ones shown; unreported sweeps are left
    out. Per row: the seed count, the seed mean of the success at the first evaluation at or past
    ``budget`` steps, the seed means of the final success, of the mean of the last three
    evaluations and of the standing-aware final score (each with its 95% bootstrap CI), how many
    seeds end with the last-three mean at or above ``goal``, the standing floor and the steps.
    """
    first = read_sweep(sweeps[0]["sweep"]) if sweeps else None
    if first is None:
        return []
    tasks = first.tasks
    budget_column, goal_column = f"success at {budget // 1000}k", f"seeds with last-3 >= {goal:g}"
    rows = []
    for entry in sweeps:
        report = read_sweep(entry["sweep"])
        if report is None:
            continue
        label, only, names = entry["label"], entry.get("methods"), entry.get("names", {})
        for task, method in dict.fromkeys((r["task"], r["method"]) for r in report.per_task):
            if task not in tasks or (only is not None and method not in only):
                continue
            score = {
                r["score"]: r for r in report.per_task if (r["task"], r["method"]) == (task, method)
            }

            def cell(name: str, score: dict = score) -> str:
                r = score.get(name)
                return interval(r["mean"], r["ci_low"], r["ci_high"]) if r else "-"

            runs = [r for r in report.runs if r["task"] == task and r["reward"] == method]
            last3 = [float(r["last3_success"]) for r in runs if r["last3_success"]]
            at_budget = [
                _success_at(report.path / r["path"], budget) for r in runs if r.get("path")
            ]
            at_budget = [v for v in at_budget if v is not None]
            final = score["final_success"]
            rows.append(
                {
                    "task": task,
                    "reward": names.get(method, f"{method} ({label})"),
                    "seeds": final["n_seeds"],
                    budget_column: (f"{sum(at_budget) / len(at_budget):.2f}" if at_budget else "-"),
                    "final success": cell("final_success"),
                    "last-3 success": cell("last3_success"),
                    goal_column: f"{sum(v >= goal for v in last3)}/{len(last3)}",
                    "standing success (final)": cell("final_standing_success"),
                    "floor": f"{float(final['floor']):.1f}" if final["floor"] else "-",
                    "steps": f"{round(int(final['steps']) / 1000)}k",
                }
            )
    return sorted(rows, key=lambda r: tasks.index(r["task"]))


def inspect_return_rows(
    sweep: str | Path,
    inspect: str | Path,
    task: str,
    methods: Sequence[str] = ("sdtw+",),
    prefix: str = "",
    reward: str = "sdtw+",
) -> list[Row]:
    """Does a learned reward rank final policies as the state reward does? One row per final
    policy of ``sweep`` on ``task`` trained with one of ``methods``: its success and the
    ``reward`` return of its final rollout through both distances, the sums of the per-step
    rewards ``seqreward inspect`` wrote, found in ``inspect`` as
    ``<prefix><task>_<method>_seed<k>_{visual,state}.csv``. The policy's run is the sweep's run
    of that task, method and seed (``summary.csv``); its ``summary.json`` gives the success.
    With more than one method a column names the reward each policy was trained with. Best
    final success first.
    """
    sweep, inspect = Path(sweep), Path(inspect)
    runs = {
        (r["task"], r["reward"], r["seed"]): r["path"]
        for r in (read_csv_rows(sweep / "summary.csv") if (sweep / "summary.csv").is_file() else [])
    }
    rows = []
    for method in methods:
        for visual in sorted(inspect.glob(f"{prefix}{task}_{method}_seed*_visual.csv")):
            seed = visual.name.split("_seed")[1].split("_")[0]
            state = inspect / visual.name.replace("_visual.csv", "_state.csv")
            run = runs.get((task, method, seed))
            summary = sweep / run / "summary.json" if run else None
            if not state.is_file() or summary is None or not summary.is_file():
                continue
            result = json.loads(summary.read_text())
            visual_return = sum(float(r[reward]) for r in read_csv_rows(visual))
            state_return = sum(float(r[reward]) for r in read_csv_rows(state))
            rows.append(
                {
                    **({"trained with": method} if len(methods) > 1 else {}),
                    "seed": seed,
                    "final success": f"{result['final_success']:.2f}",
                    "last-3 success": f"{result['last3_success']:.2f}",
                    f"{reward.upper()} return, visual": f"{visual_return:.0f}",
                    f"{reward.upper()} return, state": f"{state_return:.0f}",
                }
            )
    return sorted(rows, key=lambda r: -float(r["final success"]))


# --------------------------------------------------------------------------------------------
# Run records, encoder evaluations and reward fidelity
# --------------------------------------------------------------------------------------------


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
    "Sweep",
    "encoder_rows",
    "fidelity_rows",
    "inspect_return_rows",
    "interval",
    "json_column_rows",
    "method_rows",
    "p_better",
    "read_csv_rows",
    "read_sweep",
    "record_curve_rows",
    "run_record_rows",
    "seed_budget_rows",
    "sweep_cell_rows",
    "task_rows",
]
