"""Published claims checked one by one on a reported sweep (a row builder for results tables).

:func:`claim_rows` takes the claims as data, each naming one of :data:`CLAIM_CHECKS` (how a
ranking, a gap, a per-task best, a degrading curve or a goal on named seeds is read from the
report's CSVs) with the claim's text and the published reading as arguments; the checks' verdict
wording is the same for every table.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqreward.io import read_csv_rows

from .reported import ReportedSweep, Row, SummaryRun, p_better, read_sweep


@dataclass
class _Claims:
    """What the claim checks read: one sweep's final-score cells and aggregates."""

    report: ReportedSweep
    score: str
    reference: str
    cells: dict[tuple[str, str], Row]
    aggregate: dict[str, Row]
    rows: list[Row] = field(default_factory=list)

    @property
    def ref(self) -> str:
        return self.reference.upper()

    @property
    def methods(self) -> list[str]:
        return list(self.aggregate)

    @property
    def tasks(self) -> list[str]:
        return self.report.tasks

    @property
    def iqm(self) -> dict[str, float]:
        return {m: float(row["iqm"]) for m, row in self.aggregate.items()}

    def add(self, claim: str, paper: str, ours: str, verdict: str) -> None:
        self.rows.append(
            {"paper's claim": claim, "paper": paper, "this sweep": ours, "verdict": verdict}
        )

    def separated(self, method: str) -> str:
        """How P(reference > method) and its CI read: ahead, behind, or not separated."""
        row = self.aggregate[method]
        if not row.get("p_low"):
            return "no CI (1 seed)"
        low, high = float(row["p_low"]), float(row["p_high"])
        if low > 0.5:
            return f"{self.ref} ahead"
        return f"{self.ref} behind" if high < 0.5 else "not separated"

    def p_better(self, method: str) -> str:
        return p_better(self.aggregate[method], self.reference)

    def means(self, task: str) -> dict[str, float]:
        """Seed means per method on ``task`` (methods without a cell left out)."""
        return {
            m: float(self.cells[(task, m)]["mean"]) for m in self.methods if (task, m) in self.cells
        }

    def drops(self, eval_every: int | None) -> dict[str, dict[str, float]]:
        """Per method and task: how far the seed-mean learning curve ends below its peak."""
        every = int(eval_every or self.report.config.get("eval_every", 20_000))
        return {
            m: {t: max(c) - c[-1] for t in self.tasks if (c := self._mean_curve(t, m, every))}
            for m in self.methods
        }

    def _mean_curve(self, task: str, method: str, every: int) -> list[float]:
        """Seed-mean success at each regular evaluation (the first row past each multiple of
        ``every`` steps; late evaluations excluded) of one (task, method)."""
        curves = []
        for run in self.report.runs:
            if run["task"] == task and run["reward"] == method:
                by_block: dict[int, float] = {}
                for m in read_csv_rows(self.report.path / run["path"] / "metrics.csv"):
                    by_block.setdefault(int(m["step"]) // every, float(m["success"]))
                curves.append([by_block[k] for k in sorted(by_block)])
        if not curves:
            return []
        length = min(len(c) for c in curves)
        return [sum(c[i] for c in curves) / len(curves) for i in range(length)]


_NO_CI = "open: one seed per task, no CI"


def _highest_iqm(c: _Claims, claim: str, paper: str) -> None:
    """The reference has the highest IQM, its CI of P(reference > method) above 0.5 for all."""
    ranked = sorted(c.methods, key=lambda m: -c.iqm[m])
    reads = {m: c.separated(m) for m in c.methods if m != c.reference}
    if any(r == "no CI (1 seed)" for r in reads.values()):
        verdict = _NO_CI
    elif ranked[0] == c.reference:
        verdict = (
            "reproduces"
            if all(r == f"{c.ref} ahead" for r in reads.values())
            else f"{c.ref} highest, not separated from "
            + ", ".join(m for m, r in reads.items() if r != f"{c.ref} ahead")
        )
    else:
        behind = [m for m, r in reads.items() if r == f"{c.ref} behind"]
        verdict = (
            f"refuted: {c.ref} is behind " + ", ".join(behind)
            if behind
            else f"not reproduced: {ranked[0].upper()} higher, not separated"
        )
    c.add(claim, paper, ", ".join(f"{m.upper()} {c.iqm[m]:.2f}" for m in ranked), verdict)


def _iqm_gap(c: _Claims, claim: str, paper: str, method: str) -> None:
    """The reference's IQM is above ``method``'s (the gap's sign, read by the CI of P)."""
    if method not in c.methods:
        return
    name, gap = method.upper(), c.iqm[c.reference] - c.iqm[method]
    c.add(
        claim,
        paper,
        f"{c.iqm[c.reference]:.2f} - {c.iqm[method]:.2f} = {gap:+.2f}; "
        f"P({c.ref} > {name}) {c.p_better(method)}",
        {
            f"{c.ref} ahead": "reproduces (in sign)",
            f"{c.ref} behind": f"refuted: {name} ahead",
            "no CI (1 seed)": _NO_CI,
        }.get(c.separated(method), "not reproduced: not separated"),
    )


def _against(c: _Claims, method: str) -> str:
    return (
        f"IQM {c.ref} {c.iqm[c.reference]:.2f}, {method.upper()} {c.iqm[method]:.2f}; "
        f"P({c.ref} > {method.upper()}) {c.p_better(method)}"
    )


def _reading(c: _Claims) -> dict[str, str]:
    return {
        f"{c.ref} ahead": "reproduces",
        f"{c.ref} behind": f"refuted: {c.ref} behind",
        "no CI (1 seed)": _NO_CI,
    }


def _beats(c: _Claims, claim: str, paper: str, method: str) -> None:
    """The reference beats ``method`` (the CI of P(reference > method) above 0.5)."""
    if method not in c.methods:
        return
    verdict = _reading(c).get(c.separated(method), "not reproduced: not separated")
    c.add(claim, paper, _against(c, method), verdict)


def _lowest(c: _Claims, claim: str, paper: str, method: str) -> None:
    """``method`` has the lowest IQM, below the reference's by the CI of P."""
    if method not in c.methods:
        return
    lowest = min(c.methods, key=lambda m: c.iqm[m])
    separated = c.separated(method)
    if lowest != method:
        verdict = f"not reproduced: {lowest.upper()} lowest"
    elif separated == f"{c.ref} ahead":
        verdict = "reproduces"
    else:
        verdict = _reading(c).get(separated, f"lowest, not separated from {c.ref}")
    c.add(claim, paper, _against(c, method) + f"; lowest IQM: {lowest.upper()}", verdict)


def _best_per_task(c: _Claims, claim: str, paper: str, best: Mapping[str, str]) -> None:
    """Per task of ``best`` (task -> the method published as best): is it best here by the seed
    mean? ``{task}`` and ``{best}`` (upper case) in ``claim`` and ``paper`` are filled in."""
    for task in c.tasks:
        expected, means = best.get(task), c.means(task)
        if expected is None or not means:
            continue
        top = max(means.values())
        ties = [m for m in means if means[m] == top]
        c.add(
            claim.format(task=task, best=expected.upper()),
            paper.format(task=task, best=expected.upper()),
            "best: "
            + ", ".join(m.upper() for m in ties)
            + f" {top:.2f}; "
            + ", ".join(f"{m.upper()} {v:.2f}" for m, v in means.items() if m not in ties),
            "same best (by the mean)" if expected in ties else f"other best ({'/'.join(ties)})",
        )


def _leads_per_task(c: _Claims, claim: str, paper: Mapping[str, str]) -> None:
    """Per task of ``paper`` (task -> the published reading): is the reference's seed mean above
    every other method's? ``{task}`` in ``claim`` is filled in."""
    for task in c.tasks:
        means = c.means(task)
        if task not in paper or c.reference not in means or len(means) < 2:
            continue
        behind = [m.upper() for m in means if m != c.reference and means[c.reference] <= means[m]]
        seeds = min(int(c.cells[(task, m)]["n_seeds"]) for m in means)
        verdict = (
            "same (by the mean)"
            if not behind
            else "not reproduced: " + ", ".join(behind) + f" at or above {c.ref}"
        )
        ranked = sorted(means.items(), key=lambda item: -item[1])
        c.add(
            claim.format(task=task),
            paper[task],
            ", ".join(f"{m.upper()} {v:.2f}" for m, v in ranked),
            verdict if seeds > 1 else f"open: one seed so far ({verdict})",
        )


def _degrades(
    c: _Claims,
    claim: str,
    paper: str,
    method: str,
    at_least: int,
    drop: float = 0.1,
    eval_every: int | None = None,
) -> None:
    """``method`` degrades on at least ``at_least`` tasks: its seed-mean learning curve ends at
    least ``drop`` below its peak (evaluations every ``eval_every`` steps, default the sweep
    file's ``eval_every``)."""
    drops = c.drops(eval_every)
    degrading = {m: [t for t, d in drops[m].items() if d >= drop] for m in c.methods}
    n = len(degrading.get(method, []))
    c.add(
        claim,
        paper,
        "; ".join(f"{m.upper()} on {len(degrading[m])}/{len(c.tasks)}" for m in c.methods),
        "reproduces"
        if n >= at_least
        else f"not reproduced: {method.upper()} on {n}/{len(c.tasks)}",
    )


def _most_stable(c: _Claims, claim: str, paper: str, eval_every: int | None = None) -> None:
    """The reference's learning curves drop least from their peaks (mean over tasks)."""
    drops = c.drops(eval_every)
    mean_drop = {m: sum(drops[m].values()) / len(drops[m]) for m in c.methods}
    steadiest = min(c.methods, key=lambda m: mean_drop[m])
    c.add(
        claim,
        paper,
        "mean drop from the curve's peak: "
        + ", ".join(f"{m.upper()} {mean_drop[m]:.2f}" for m in c.methods),
        "reproduces"
        if steadiest == c.reference
        else f"not reproduced: {steadiest.upper()} steadiest",
    )


def _seed_goal(
    c: _Claims,
    claim: str,
    task: str,
    seeds: Sequence[int],
    needed: int,
    at_least: float,
    method: str | None = None,
    score: str = "last3_success",
    score_label: str = "last-3",
    paper: str = "-",
) -> None:
    """A goal set on named ``seeds``: ``score`` of ``method`` (default: the reference) on
    ``task`` at or above ``at_least`` on at least ``needed`` of them ("open" while the missing
    seeds could still meet it). Later seeds are counted beside it, against the same bar."""
    method = method or c.reference
    values = {
        int(r["seed"]): float(r[score])
        for r in c.report.runs
        if r["task"] == task and r["reward"] == method and r[score]
    }
    goal = {seed: v for seed, v in values.items() if seed in seeds}
    if not goal:
        return
    reached = sum(v >= at_least for v in goal.values())
    ours = f"{score_label} per seed: " + ", ".join(f"{v:.2f}" for v in goal.values())
    if len(values) > len(goal):
        ours += (
            f"; all {len(values)} seeds: {sum(v >= at_least for v in values.values())} "
            f">= {at_least:g} (mean {sum(values.values()) / len(values):.2f})"
        )
    if reached >= needed:
        verdict = "met"
    else:
        verdict = "open" if reached + len(seeds) - len(goal) >= needed else "not met"
    c.add(claim, paper, ours, f"{verdict} ({reached}/{len(goal)} seeds)")


#: The claim checks :func:`claim_rows` knows: name -> check (its keyword arguments are the
#: claim's fields, besides ``check``).
CLAIM_CHECKS: dict[str, Callable[..., None]] = {
    "highest-iqm": _highest_iqm,
    "iqm-gap": _iqm_gap,
    "beats": _beats,
    "lowest": _lowest,
    "best-per-task": _best_per_task,
    "leads-per-task": _leads_per_task,
    "degrades": _degrades,
    "most-stable": _most_stable,
    "seed-goal": _seed_goal,
}


def _aggregate_against(
    report: ReportedSweep, score: str, reference: str, methods: Sequence[str]
) -> dict[str, Row]:
    """aggregate.csv's rows for another reference than the report's: IQM over tasks x seeds and
    P(``reference`` > method) with rliable's CIs, from the runs' summaries, on the tasks where
    every method ran (its first ``k`` seeds each; no CI where ``k`` is 1)."""
    from seqreward.evaluation.statistics import improvement_estimates, iqm_estimates
    from seqreward.experiments.report import score_matrices

    runs = [SummaryRun(r["reward"], r) for r in report.runs if r["reward"] in methods]
    ran = [
        t
        for t in report.tasks
        if all(any((x.reward, x.task) == (m, t) for x in runs) for m in methods)
    ]
    matrices, _, _ = score_matrices(runs, methods, score, ran)
    if reference not in matrices:
        return {}
    iqm = iqm_estimates(matrices)
    better = improvement_estimates(matrices, reference)
    one_seed = min(len(matrix) for matrix in matrices.values()) < 2
    rows = {}
    for method in matrices:
        point, low, high = iqm[method]
        row = {"method": method, "tasks": str(len(ran)), "iqm": str(point)}
        row.update(
            {"iqm_low": "" if one_seed else str(low), "iqm_high": "" if one_seed else str(high)}
        )
        p, p_low, p_high = better.get(method, (float("nan"),) * 3)
        row[f"p_{reference}_better"] = "" if method == reference else str(round(p, 4))
        row["p_low"] = "" if one_seed or method == reference else str(p_low)
        row["p_high"] = "" if one_seed or method == reference else str(p_high)
        rows[method] = row
    return rows


def claim_rows(
    sweep: str | Path,
    claims: Sequence[Mapping[str, Any]],
    score: str = "final_success",
    reference: str = "sdtw+",
    seeds_column: str | None = None,
    methods: Sequence[str] | None = None,
) -> list[Row]:
    """Published claims checked one by one on ``sweep``: rows of (paper's claim, paper, this
    sweep, verdict).

    ``claims``: one mapping per claim, in row order, ``check`` naming one of
    :data:`CLAIM_CHECKS` and the rest its arguments (the claim's text ``claim``, the published
    reading ``paper``, the methods or tasks it is about). Rankings go by ``score``: aggregate
    ones by the IQM over tasks x seeds and count as reproduced only when the CI of
    P(``reference`` > method) excludes 0.5; per-task ones by the seed mean. A check whose
    methods did not run adds no row. With ``seeds_column`` every row also gives the fewest seeds
    of any (task, method). With ``methods``, only those count (a comparison's own rewards, not
    a baseline run on some of its tasks in a folder of its own). No rows before the report or
    without ``reference``.
    """
    report = read_sweep(sweep)
    if report is None:
        return []
    aggregate = report.aggregates(score)
    cells = report.cells(score)
    if methods is not None:
        aggregate = {m: row for m, row in aggregate.items() if m in methods}
        cells = {key: row for key, row in cells.items() if key[1] in methods}
    if reference not in aggregate:
        return []
    if any(f"p_{reference}_better" not in row for row in aggregate.values()):
        aggregate = _aggregate_against(report, score, reference, list(aggregate))
    c = _Claims(report, score, reference, cells, aggregate)
    for spec in claims:
        args = dict(spec)
        name = args.pop("check")
        if name not in CLAIM_CHECKS:
            raise ValueError(f"unknown claim check {name!r}; known: {sorted(CLAIM_CHECKS)}")
        CLAIM_CHECKS[name](c, **args)
    if seeds_column:
        n_seeds = str(min(int(r["n_seeds"]) for r in c.cells.values()))
        for row in c.rows:
            row[seeds_column] = n_seeds
    return c.rows


__all__ = ["CLAIM_CHECKS", "claim_rows"]
