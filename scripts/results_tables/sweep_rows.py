"""Row builders of one or several reported sweeps' tables, read from the report's CSVs.

Every builder takes the sweep directories it reads (:mod:`results_tables.reported`) and the
labels, scores and reference it prints as arguments, and returns the rows of one CSV (a list of
dicts, ``column -> cell``, cells already formatted), or no rows before the report exists: one
row per method or per task with each task's seed means and the aggregates (:func:`method_rows`,
:func:`task_rows`), per (task, method) cell (:func:`score_rows`, :func:`sweep_cell_rows`), and
the seeds a gap would need (:func:`seed_budget_rows`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seqreward.io import read_csv_rows

from .reported import Row, interval, p_better, read_sweep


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


__all__ = ["method_rows", "score_rows", "seed_budget_rows", "sweep_cell_rows", "task_rows"]
