"""Row builders of budgets: what each comparison's learner was given (agent steps and gradient
updates) beside what the authors' was, the budget study's cells, and each method's aggregates
over the same tasks of sweeps at several budgets (computed here from the runs' summaries).

They read what ``seqreward report`` writes into a sweep folder (``summary.csv``: one row per
run with its ``steps`` and ``updates``; ``per_task.csv``: each cell's mean and CI) and, for
single-run records copied under ``docs/``, their ``summary.json`` files.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seqreward.io import read_csv_rows

from .reported import Row, SummaryRun, interval, read_sweep


def _thousands(value: float) -> str:
    """``18.7k``, ``150k``, ``2M``: a count as the tables write budgets."""
    if value >= 1e6:
        return f"{value / 1e6:.3g}M"
    return f"{value / 1e3:.3g}k"


def _budget_cells(steps: Sequence[float], updates: Sequence[float]) -> dict[str, str]:
    """The medians of a comparison's runs' agent steps and gradient updates, and their ratio."""
    known = [u for u in updates if u == u]  # NaN: a record that counts none
    median_steps = statistics.median(steps)
    if not known:
        return {"agent steps": _thousands(median_steps), "updates": "-", "updates per step": "-"}
    median_updates = statistics.median(known)
    ratio = statistics.median(u / s for u, s in zip(updates, steps, strict=True) if u == u)
    return {
        "agent steps": _thousands(median_steps),
        "updates": _thousands(median_updates),
        "updates per step": f"{ratio:.3f}",
    }


def _wall_cell(walls: Sequence[float]) -> str:
    """A comparison's run wall times: ``median [min-max]`` minutes."""
    minutes = sorted(w / 60 for w in walls)
    return f"{statistics.median(minutes):.1f} [{minutes[0]:.1f}-{minutes[-1]:.1f}]"


def _majority(values: Sequence[float], seeds: int) -> str:
    """``yes`` when the values above 0 are a majority of ``seeds``, ``no`` when the seeds still
    to come cannot make them one, else ``pending``."""
    needed = seeds // 2 + 1
    above = sum(v > 0 for v in values)
    if above >= needed:
        return "yes"
    return "pending" if above + seeds - len(values) >= needed else "no"


def _sweep_budget(
    sweep: Path, algo: str | None
) -> tuple[int, list[float], list[float], list[float]]:
    rows = read_csv_rows(sweep / "summary.csv")
    rows = [r for r in rows if algo is None or r["algo"] == algo]
    steps = [float(r["steps"]) for r in rows]
    updates = [float(r["updates"]) if r.get("updates", "") != "" else float("nan") for r in rows]
    walls = [float(r["wall_seconds"]) for r in rows]
    return len(rows), steps, updates, walls


def _records_budget(
    records: Path, pattern: str, env: str
) -> tuple[int, list[float], list[float], list[float]]:
    """Single-run records (``summary.json`` files renamed, no config beside them): their
    counted updates, or for a record before the count what ``env``'s default config made
    (the settings those runs were trained with)."""
    from seqreward.registry import get_env

    config_class = get_env(env).config_class
    steps, updates, walls = [], [], []
    for path in sorted(records.glob(pattern)):
        summary = json.loads(path.read_text())
        steps.append(float(summary["steps"]))
        walls.append(float(summary["wall_seconds"]))
        counted = summary.get("updates")
        if counted is None:
            counted = config_class.updates_made({}, int(summary["steps"]))
        updates.append(float(counted))
    return len(steps), steps, updates, walls


def learner_budget_rows(comparisons: Sequence[Mapping[str, Any]]) -> list[Row]:
    """One row per learning comparison: our learner's agent steps, gradient updates and their
    ratio (medians over the comparison's runs), the runs' wall times (this machine, two runs
    side by side, as recorded), beside the authors' learner, steps and updates.

    Each comparison has ``label``, ``learner`` (ours, in words), ``authors`` (``learner``,
    ``steps``, ``updates``: the published setting, as text) and either ``sweep`` (a report's
    folder; ``algo`` keeps one algorithm's runs) or ``records`` + ``pattern`` + ``env``
    (single-run ``summary.json`` records). A comparison whose records are missing is left out.
    """
    rows = []
    for comparison in comparisons:
        if "sweep" in comparison:
            sweep = Path(comparison["sweep"])
            if not (sweep / "summary.csv").is_file():
                continue
            runs, steps, updates, walls = _sweep_budget(sweep, comparison.get("algo"))
        else:
            found = _records_budget(
                Path(comparison["records"]), comparison["pattern"], comparison["env"]
            )
            runs, steps, updates, walls = found
        if not runs:
            continue
        authors = comparison["authors"]
        rows.append(
            {
                "comparison": comparison["label"],
                "learner": comparison["learner"],
                "runs": str(runs),
                **_budget_cells(steps, updates),
                "run wall minutes, median [range]": _wall_cell(walls),
                "authors' learner": authors["learner"],
                "authors' steps": authors["steps"],
                "authors' updates": authors["updates"],
            }
        )
    return rows


def budget_study_rows(
    sources: Sequence[Mapping[str, Any]],
    score: str = "final_success_steps",
    published: Mapping[str, Mapping[str, Any]] | None = None,
    published_demo: str = "medium",
    seeds: int = 3,
) -> list[Row]:
    """The budget study's cells, one row per (task, reward, updates per step, demo): the mean
    ``score`` over seeds with the report's bootstrap CI, the seeds above 0 (a cell learns on at
    least 2 of ``seeds``; ``pending`` while its unfinished seeds could still make it), the
    median updates and wall time per run.

    Each source is a sweep folder with ``sweep``, ``ratio`` (its updates per agent step, as
    text), ``demo`` (``medium`` or ``none``) and optional ``tasks`` / ``rewards`` filters (a
    reused comparison folder contributes the study's cells only). ``published``: ``{task:
    {reward: value}}``, the authors' number per task on the ``published_demo`` demos (their
    per-task numbers are of the misaligned ones), a column of its own. A
    source whose records are missing is left out (the study fills in as it runs).
    """
    rows = []
    for source in sources:
        sweep = Path(source["sweep"])
        if not (sweep / "summary.csv").is_file():
            continue
        tasks, rewards = source.get("tasks"), source.get("rewards")
        runs = read_csv_rows(sweep / "summary.csv")
        cells = {
            (r["task"], r["method"]): r
            for r in read_csv_rows(sweep / "per_task.csv")
            if r["score"] == score
        }
        for (task, reward), cell in sorted(cells.items()):
            if (tasks and task not in tasks) or (rewards and reward not in rewards):
                continue
            group = [r for r in runs if (r["task"], r["reward"]) == (task, reward)]
            values = [float(r[score]) for r in group]
            learned, learns = sum(v > 0 for v in values), _majority(values, seeds)
            updates = [float(r["updates"]) for r in group if r.get("updates", "") != ""]
            authors: Any = "-"
            if source["demo"] == published_demo:
                authors = (published or {}).get(task, {}).get(reward, "-")
            if isinstance(authors, int | float):
                authors = f"{authors:.2f}"
            rows.append(
                {
                    "task": task,
                    "reward": reward,
                    "demo": source["demo"],
                    "updates per step": str(source["ratio"]),
                    "success steps [95% CI]": interval(
                        f"{float(cell['mean']):.2f}", cell["ci_low"], cell["ci_high"]
                    ),
                    "seeds above 0": f"{learned} of {len(values)}",
                    "learns": learns,
                    "updates": _thousands(statistics.median(updates)) if updates else "-",
                    "wall s": f"{statistics.median(float(r['wall_seconds']) for r in group):.0f}",
                    "authors, 1M steps": str(authors),
                }
            )
    order = {"medium": 0, "none": 1}
    rows.sort(
        key=lambda r: (order.get(r["demo"], 2), r["task"], r["reward"], r["updates per step"])
    )
    return rows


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
    from seqreward.experiments.report import score_matrices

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
            SummaryRun(method_of(r), r)
            for report in reports
            for r in report.runs
            if r["task"] in entry_tasks
        ]
        found = dict.fromkeys(run.reward for run in runs)
        listed = [m for m in methods if m in found] if methods is not None else list(found)
        ran = {(run.reward, run.task) for run in runs}
        complete = [m for m in listed if all((m, t) in ran for t in entry_tasks)]
        matrices = {
            score: score_matrices(runs, complete, score, entry_tasks)[0] for score in scores
        }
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


def budget_decision_rows(
    sources: Sequence[Mapping[str, Any]],
    four: Sequence[str],
    baseline: str = "0.125",
    reward: str = "orca",
    score: str = "final_success_steps",
    seeds: int = 3,
    rerun_runs: int = 150,
    workers: int = 2,
    reps: int = 2000,
) -> list[Row]:
    """The budget study's decision rule (docs/metaworld/budget-study.md), applied to the
    records: one row per ratio other than ``baseline`` with ``reward``'s IQM [95% CI] on the
    tasks it was run on, the baseline's on the same tasks, whether it qualifies (its CI above
    the baseline's), its IQM on the ``four`` tasks every ratio was run on, its median wall time
    per run; then one row with the decision and what rerunning the comparison (``rerun_runs``
    runs, ``workers`` at a time) costs at the chosen ratio. While a ratio lacks runs
    (``seeds`` x its tasks), it and the decision read ``pending``.

    ``sources``: ``{"sweep": folder, "ratio": text, "tasks": [...]}``; the baseline's may be
    several folders (one entry each).
    """
    import numpy as np

    from seqreward.evaluation.statistics import iqm_estimates

    runs: dict[str, list[Row]] = {}
    tasks_of: dict[str, list[str]] = {}
    for source in sources:
        ratio, tasks = str(source["ratio"]), list(source["tasks"])
        tasks_of.setdefault(ratio, [])
        tasks_of[ratio] += [t for t in tasks if t not in tasks_of[ratio]]
        summary = Path(source["sweep"]) / "summary.csv"
        if summary.is_file():
            runs.setdefault(ratio, [])
            runs[ratio] += [
                r for r in read_csv_rows(summary) if r["reward"] == reward and r["task"] in tasks
            ]

    def complete(ratio: str, tasks: Sequence[str]) -> bool:
        found = {(r["task"], r["seed"]) for r in runs.get(ratio, []) if r["task"] in tasks}
        return len(found) >= seeds * len(tasks)

    def estimate(ratio: str, tasks: Sequence[str]) -> tuple[float, float, float]:
        by_task = {t: [r for r in runs[ratio] if r["task"] == t] for t in tasks}
        by_task = {t: sorted(rs, key=lambda r: int(r["seed"]))[:seeds] for t, rs in by_task.items()}
        matrix = np.array([[float(r[score]) for r in by_task[t]] for t in tasks]).T
        return iqm_estimates({reward: matrix}, reps=reps)[reward]

    def fmt(value: tuple[float, float, float]) -> str:
        return f"{value[0]:.2f} [{value[1]:.2f}, {value[2]:.2f}]"

    columns = [
        *("updates per step", "tasks", f"{reward} IQM [95% CI]", f"{baseline} on the same tasks"),
        *("qualifies", "IQM on the four", "median wall s", "note"),
    ]

    def table(rows: list[Row]) -> list[Row]:  # one header for pending and decided rows alike
        return [{k: row.get(k, "") for k in columns} for row in rows]

    rows, decided = [], {}
    for ratio in sorted((r for r in tasks_of if r != baseline), key=float):
        tasks = tasks_of[ratio]
        row = {"updates per step": ratio, "tasks": ", ".join(tasks)}
        if not complete(ratio, tasks) or not complete(baseline, tasks):
            done = len({(r["task"], r["seed"]) for r in runs.get(ratio, [])})
            row.update({"qualifies": "pending", "note": f"{done} of {seeds * len(tasks)} runs"})
            rows.append(row)
            decided[ratio] = None
            continue
        mine, base, on_four = (
            estimate(ratio, tasks),
            estimate(baseline, tasks),
            estimate(ratio, four),
        )
        walls = [float(r["wall_seconds"]) for r in runs[ratio]]
        qualifies = mine[1] > base[2]
        row.update(
            {
                f"{reward} IQM [95% CI]": fmt(mine),
                f"{baseline} on the same tasks": fmt(base),
                "qualifies": "yes" if qualifies else "no",
                "IQM on the four": fmt(on_four),
                "median wall s": f"{statistics.median(walls):.0f}",
            }
        )
        rows.append(row)
        decided[ratio] = (qualifies, on_four, statistics.median(walls))
    if any(v is None for v in decided.values()) or not decided:
        rows.append({"updates per step": "decision", "qualifies": "pending"})
        return table(rows)
    qualifying = {r: v for r, v in decided.items() if v[0]}
    if not qualifying:
        chosen, why = baseline, "no ratio qualifies: the misses are not the learner's budget"
        wall = statistics.median(float(r["wall_seconds"]) for r in runs[baseline])
    else:
        best = max(qualifying, key=lambda r: qualifying[r][1][0])
        overlapping = [r for r, v in qualifying.items() if v[1][2] >= qualifying[best][1][1]]
        chosen = min(overlapping, key=lambda r: (float(r), qualifying[r][2]))
        why = f"the smallest qualifying ratio whose CI on the four overlaps the best's ({best})"
        wall = qualifying[chosen][2]
    hours = rerun_runs * wall / workers / 3600
    rows.append(
        {
            "updates per step": "decision",
            "tasks": chosen,
            "qualifies": why,
            "median wall s": f"{wall:.0f}",
            "note": f"rerunning the comparison: {rerun_runs} runs, ~{hours:.0f} h with {workers}",
        }
    )
    return table(rows)


def _seed_scores(folder: Path, score: str) -> dict[tuple[str, str], list[float]]:
    """``{(task, reward): each run's score}`` from a reported folder's ``summary.csv``."""
    found: dict[tuple[str, str], list[float]] = {}
    for run in read_csv_rows(folder / "summary.csv"):
        found.setdefault((run["task"], run["reward"]), []).append(float(run[score]))
    return found


def _above(values: Sequence[float]) -> str:
    """``2 of 3``: the runs above 0 of those recorded."""
    return f"{sum(v > 0 for v in values)} of {len(values)}"


def ceiling_rows(
    sources: Sequence[Mapping[str, Any]],
    methods: Sequence[str],
    ceiling: str = "env",
    score: str = "final_success_steps",
    seeds: int = 3,
) -> list[Row]:
    """Each reward beside the learner's ceiling at the same budget: one row per (demo, task)
    with the ``ceiling`` reward's mean ``score`` [95% CI] and seeds above 0, then per method of
    ``methods`` whether it learns (above 0 on a majority of ``seeds``) and, where it does not,
    whether **the reward fails** (the ceiling learns the task: the learner can solve it at this
    budget) or the task is **beyond** the learner (the ceiling does not learn it either); a last
    row per demo counts the tasks of each kind.

    ``sources``: ``{"sweep": the rewards' reported folder, "demo": its label, "ceiling": the
    ceiling's reported folder}`` (``ceiling`` optional: by default the rewards' own folder).
    A method without runs on a task reads ``-``; a cell whose seeds could still decide it,
    ``pending``.
    """
    rows = []
    for source in sources:
        sweep = Path(source["sweep"])
        top = Path(source.get("ceiling", sweep))
        if not (sweep / "summary.csv").is_file() or not (top / "summary.csv").is_file():
            continue
        found = _seed_scores(sweep, score)
        ceiling_found = found if top == sweep else _seed_scores(top, score)
        tops = {task: v for (task, reward), v in ceiling_found.items() if reward == ceiling}
        cells = {
            r["task"]: r
            for r in read_csv_rows(top / "per_task.csv")
            if r["score"] == score and r["method"] == ceiling
        }
        tasks = sorted(t for t in tops if any((t, m) in found for m in methods))
        counts = {m: dict.fromkeys(("yes", "fails", "beyond", "pending"), 0) for m in methods}
        learned = 0
        for task in tasks:
            top_learns, cell = _majority(tops[task], seeds), cells[task]
            learned += top_learns == "yes"
            row = {
                "demo": source["demo"],
                "task": task,
                f"{ceiling} [95% CI]": interval(cell["mean"], cell["ci_low"], cell["ci_high"]),
                f"{ceiling} seeds above 0": _above(tops[task]),
                f"{ceiling} learns": top_learns,
            }
            for method in methods:
                values = found.get((task, method))
                if values is None:
                    row[method] = "-"
                    continue
                kind = _majority(values, seeds)
                if kind == "no":
                    kind = {"yes": "fails", "no": "beyond"}.get(top_learns, "pending")
                counts[method][kind] += 1
                row[method] = f"{kind} ({_above(values)})"
            rows.append(row)
        total = {"demo": source["demo"], "task": f"{len(tasks)} tasks"}
        total[f"{ceiling} learns"] = f"{learned} of {len(tasks)}"
        for method in methods:
            total[method] = ", ".join(f"{k} {n}" for k, n in counts[method].items() if n)
        rows.append(total)
    columns = list(dict.fromkeys(k for row in rows for k in row))
    return [{k: row.get(k, "") for k in columns} for row in rows]


__all__ = [
    "budget_decision_rows",
    "budget_rows",
    "budget_study_rows",
    "ceiling_rows",
    "learner_budget_rows",
]
