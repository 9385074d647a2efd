"""README results tables generated from the CSV files they summarise, never typed by hand.

A table in a Markdown file sits between two marker lines::

    <!-- results-table: docs/nav/figure6.csv -->
    | method | demo | ... |
    <!-- /results-table -->

and :func:`render_tables` rewrites what lies between them from the CSV (path relative to the
repository root): one column per CSV column, in order, values exactly as the CSV spells them
(whoever writes the CSV chooses the precision). An optional ``columns=a,b,c`` after the path keeps
those columns in that order. ``scripts/render-results.py`` applies it to the README;
``--check`` (and a test) fails when a table and its CSV disagree.
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Callable
from pathlib import Path

MARKER = re.compile(
    r"^<!-- results-table: (?P<path>\S+)(?: columns=(?P<columns>\S+))? -->\n"
    r"(?P<body>.*?)"
    r"^<!-- /results-table -->$",
    re.MULTILINE | re.DOTALL,
)


def markdown_table(path: str | Path, columns: list[str] | None = None) -> str:
    """The Markdown table of a CSV file (header row from the CSV's header)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"results table source {path} does not exist; regenerate it.")
    with path.open(newline="") as handle:
        reader = csv.DictReader(handle)
        names = list(reader.fieldnames or [])
        rows = list(reader)
    if columns:
        missing = [c for c in columns if c not in names]
        if missing:
            raise ValueError(f"{path} has no column(s) {missing}; its columns are {names}.")
        names = columns

    def cell(value: str | None) -> str:
        return (value or "").replace("|", "\\|")

    lines = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    lines += ["| " + " | ".join(cell(row[n]) for n in names) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def render_tables(text: str, root: str | Path) -> str:
    """``text`` with every marked table regenerated from its CSV under ``root``."""
    root = Path(root)

    def replace(match: re.Match) -> str:
        columns = match["columns"].split(",") if match["columns"] else None
        header = match.group(0).splitlines()[0]
        table = markdown_table(root / match["path"], columns)
        return f"{header}\n{table}<!-- /results-table -->"

    return MARKER.sub(replace, text)


def stale_tables(text: str, root: str | Path) -> list[str]:
    """CSV paths of the marked tables in ``text`` that differ from their CSV."""
    root = Path(root)
    stale = []
    for match in MARKER.finditer(text):
        columns = match["columns"].split(",") if match["columns"] else None
        if match["body"] != markdown_table(root / match["path"], columns):
            stale.append(match["path"])
    return stale


def humanoid_runs_rows(root: str | Path) -> list[dict[str, str]]:
    """One row per single-run record, ``docs/humanoid_runs/<task>_<reward>_<algo>-seed<k>``
    ``.summary.json``.

    ``<reward>`` may carry ``-visual`` (visual distance) and ``-confidence`` (rewards scaled by
    the encoder's confidence); ``<algo>`` is ``sac`` or ``crossq<critic width>``.
    """
    rows = []
    for path in sorted((Path(root) / "docs" / "humanoid_runs").glob("*.summary.json")):
        task, reward, algo_seed = path.name.removesuffix(".summary.json").split("_")
        algo = algo_seed.split("-seed")[0]
        if algo.startswith("crossq"):
            algo = f"CrossQ (critic {algo.removeprefix('crossq')})"
        else:
            algo = algo.upper()
        s = json.loads(path.read_text())
        floor = s.get("still_standing_floor")
        rows.append(
            {
                "task": task,
                "reward": reward,
                "algo": algo,
                "steps": f"{round(s['steps'] / 1000)}k",
                "final success": f"{s['final_success']:.2f}",
                "best success": f"{s['best_success']:.2f}",
                "floor": "-" if floor is None else f"{floor:.1f}",
                "final torso height": f"{s['final_torso_height']:.2f}",
                "env steps/s": f"{s['steps_per_second']:.0f}",
            }
        )
    return rows


#: Single runs compared in the README's "training from video" table (left-arm-out, CrossQ with a
#: 256-wide critic, seed 9): record name -> row label.
FROM_VIDEO_RUNS = {
    "left-arm-out_sdtw+_crossq256-seed9": "state",
    "left-arm-out_sdtw+-visual_crossq256-seed9": "visual (eq. 5)",
    "left-arm-out_sdtw+-visual-confidence_crossq256-seed9": "visual (confidence x reward)",
    "left-arm-out_roboclip-visual_crossq256-seed9": "visual, RoboCLIP-style",
}


def from_video_rows(root: str | Path) -> list[dict[str, str]]:
    """Ordered success at every 20k steps of the state- and visual-distance single runs."""
    records = Path(root) / "docs" / "humanoid_runs"
    rows = []
    for name, label in FROM_VIDEO_RUNS.items():
        if not (records / f"{name}.metrics.csv").is_file():
            return []
        metrics = _read_csv(records / f"{name}.metrics.csv")
        summary = json.loads((records / f"{name}.summary.json").read_text())
        row = {"distance": label}
        for k in range(20_000, 200_001, 20_000):
            # evaluations land at the first rollout boundary past each 20k
            hit = [m for m in metrics if k <= int(m["step"]) < k + 1_000]
            row[f"{k // 1000}k"] = f"{float(hit[0]['success']):.2f}" if hit else "-"
        row["env steps/s"] = f"{summary['steps_per_second']:.0f}"
        row["reward share"] = f"{100 * summary['reward_share']:.2f}%"
        rows.append(row)
    return rows


def interval(value: str, low: str, high: str) -> str:
    """``"0.50 [0.33, 0.67]"`` from a report's value and CI bounds (just the value without a CI)."""
    return f"{float(value):.2f}" + (f" [{float(low):.2f}, {float(high):.2f}]" if low else "")


def _in_sweep_order(sweep: Path, methods: list[str]) -> list[str]:
    """``methods`` in the order of the sweep file's ``rewards`` (unknown ones last), when known."""
    if not (sweep / "sweep.json").is_file():
        return methods
    order = json.loads((sweep / "sweep.json").read_text()).get("rewards", [])
    return sorted(methods, key=lambda m: order.index(m) if m in order else len(order))


def _read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def nav_ten_seed_rows(root: str | Path) -> list[dict[str, str]]:
    """Figure 6 over seeds from ``results/nav`` (the CSVs ``seqreward report`` wrote there).

    Per method: each demo's mean final ordered success with its 95% bootstrap CI over seeds, how
    many seeds end at 1.0 and the ordered success of the greedy soft-optimal path at the sweep's
    ent_coef (``docs/nav/audit-<demo>/soft_optimal.csv``), then the IQM over demos x seeds with
    rliable's CI and the probability that SDTW+ beats the method.
    """
    sweep = Path(root) / "results" / "nav"
    if not (sweep / "per_task.csv").is_file():
        return []  # not reported yet: nothing to derive
    per_task = [r for r in _read_csv(sweep / "per_task.csv") if r["score"] == "final_success"]
    aggregate = {
        r["method"]: r for r in _read_csv(sweep / "aggregate.csv") if r["score"] == "final_success"
    }
    demos = list(dict.fromkeys(r["task"] for r in per_task))
    methods = list(dict.fromkeys(r["method"] for r in per_task))
    ent_coef = json.loads((sweep / "sweep.json").read_text()).get("ent_coef", 0.25)
    runs = _read_csv(sweep / "summary.csv")  # the runs the report saw

    rows = []
    for method in methods:
        row = {"method": method}
        for demo in demos:
            cell = next(r for r in per_task if r["task"] == demo and r["method"] == method)
            finals = [
                float(r["final_success"])
                for r in runs
                if r["task"] == demo and r["reward"] == method
            ]
            row[f"{demo}: mean [95% CI]"] = interval(cell["mean"], cell["ci_low"], cell["ci_high"])
            row[f"{demo}: seeds at 1.0"] = f"{sum(f == 1.0 for f in finals)}/{len(finals)}"
            audit = Path(root) / "docs" / "nav" / f"audit-{demo}" / "soft_optimal.csv"
            predicted = [
                r["greedy_success"]
                for r in (_read_csv(audit) if audit.is_file() else [])
                if r["method"] == method and float(r["alpha"]) == ent_coef
            ]
            row[f"{demo}: soft optimum"] = f"{float(predicted[0]):.2f}" if predicted else "-"
        agg = aggregate[method]
        row["IQM, both demos [95% CI]"] = interval(agg["iqm"], agg["iqm_low"], agg["iqm_high"])
        p_better = agg.get("p_sdtw+_better", "")
        row["P(SDTW+ > method)"] = (
            "-" if not p_better else interval(p_better, agg["p_low"], agg["p_high"])
        )
        rows.append(row)
    return rows


#: The paper's Fig. 7 (IQM of final success, six tasks, 8 seeds, SAC 2M steps, visual distance):
#: SDTW+ 91.7%, "outperforming OT by 56.2%"; the other methods' values are only drawn.
PAPER_FIG7 = {"sdtw+": 0.917, "ot": 0.917 - 0.562}


def humanoid_sweep_rows(root: str | Path, score: str = "final_success") -> list[dict[str, str]]:
    """The six-task humanoid sweep (``results/humanoid-cpu``) as the paper's Fig. 7 table.

    One row per task (mean of ``score`` over seeds with its 95% bootstrap CI and the seed
    count ``n``), then the IQM over tasks x seeds and P(SDTW+ > method) with rliable's CIs, then the
    paper's numbers (success only).
    """
    sweep = Path(root) / "results" / "humanoid-cpu"
    if not (sweep / "per_task.csv").is_file():
        return []
    every = _read_csv(sweep / "per_task.csv")
    per_task = [r for r in every if r["score"] == score]
    aggregate = {r["method"]: r for r in _read_csv(sweep / "aggregate.csv") if r["score"] == score}
    # the same columns for every score
    methods = _in_sweep_order(sweep, list(dict.fromkeys(r["method"] for r in every)))
    tasks = list(dict.fromkeys(r["task"] for r in every))

    rows = []
    for task in tasks:
        row = {"task": task}
        for method in methods:
            cell = [r for r in per_task if r["task"] == task and r["method"] == method]
            row[method] = (
                f"{interval(cell[0]['mean'], cell[0]['ci_low'], cell[0]['ci_high'])} "
                f"(n={cell[0]['n_seeds']})"
                if cell
                else "-"
            )
        floors = {r["floor"] for r in per_task if r["task"] == task and r["floor"]}
        row["floor"] = f"{float(floors.pop()):.1f}" if len(floors) == 1 else "-"
        rows.append(row)
    iqm = {"task": "**IQM** over tasks x seeds"}
    better = {"task": "P(SDTW+ > method)"}
    for method in methods:
        agg = aggregate.get(method)
        iqm[method] = interval(agg["iqm"], agg["iqm_low"], agg["iqm_high"]) if agg else "-"
        p_better = agg.get("p_sdtw+_better", "") if agg else ""
        better[method] = interval(p_better, agg["p_low"], agg["p_high"]) if p_better else "-"
    rows += [{**iqm, "floor": ""}, {**better, "floor": ""}]
    if score == "final_success":
        paper = {"task": "paper, Fig. 7 (IQM)"}
        for method in methods:
            paper[method] = f"{PAPER_FIG7[method]:.3f}" if method in PAPER_FIG7 else "below SDTW+"
        rows.append({**paper, "floor": ""})
    return rows


#: The paper's per-task verdicts (Sec. 4.3, Fig. 8): SDTW+ best on four tasks, "slightly worse
#: than DTW+" on the two arm-up tasks.
PAPER_FIG8_BEST = {
    "both-arms-out": "sdtw+",
    "both-arms-down": "sdtw+",
    "left-arm-out": "sdtw+",
    "right-arm-out": "sdtw+",
    "left-arm-up": "dtw+",
    "right-arm-up": "dtw+",
}

#: A method "degrades" on a task when its seed-mean learning curve ends this far below its peak.
DEGRADE_DROP = 0.1


def _sweep_inputs(root: str | Path, name: str = "humanoid-cpu"):
    """``results/<name>``'s runs, per-task means and aggregates (final success), or None before
    a report."""
    sweep = Path(root) / "results" / name
    if not (sweep / "per_task.csv").is_file():
        return None
    runs = _read_csv(sweep / "summary.csv")
    per_task = {
        (r["task"], r["method"]): r
        for r in _read_csv(sweep / "per_task.csv")
        if r["score"] == "final_success"
    }
    aggregate = {
        r["method"]: r for r in _read_csv(sweep / "aggregate.csv") if r["score"] == "final_success"
    }
    aggregate = {m: aggregate[m] for m in _in_sweep_order(sweep, list(aggregate))}
    return sweep, runs, per_task, aggregate


def _mean_curve(sweep: Path, runs: list[dict[str, str]], task: str, method: str) -> list[float]:
    """Seed-mean ordered success at each regular evaluation (every 20k) of one (task, method)."""
    curves = []
    for run in runs:
        if run["task"] == task and run["reward"] == method:
            metrics = _read_csv(sweep / run["path"] / "metrics.csv")
            # the regular evaluations: the first row past each 20k boundary (late ones excluded)
            by_block: dict[int, float] = {}
            for m in metrics:
                by_block.setdefault(int(m["step"]) // 20_000, float(m["success"]))
            curves.append([by_block[k] for k in sorted(by_block)])
    length = min(len(c) for c in curves)
    return [sum(c[i] for c in curves) / len(curves) for i in range(length)]


def _separated(p_row: dict[str, str]) -> str:
    """How P(SDTW+ > method) and its CI read: ahead, behind, or not separated."""
    if not p_row.get("p_low"):
        return "no CI (1 seed)"
    low, high = float(p_row["p_low"]), float(p_row["p_high"])
    return "SDTW+ ahead" if low > 0.5 else "SDTW+ behind" if high < 0.5 else "not separated"


def humanoid_claim_rows(root: str | Path) -> list[dict[str, str]]:
    """The paper's humanoid claims (Sec. 4.3, Figs. 7-8) checked one by one on the sweep.

    A claim about a ranking counts as reproduced only when the ranking holds *and* the CI of
    P(SDTW+ > method) (rliable, over tasks x seeds) excludes 0.5; per-task rankings go by the
    seed mean, with the per-task CIs in ``six_tasks_success.csv``. "Degrades" means the seed-mean
    learning curve ends at least :data:`DEGRADE_DROP` below its peak.
    """
    inputs = _sweep_inputs(root)
    if inputs is None:
        return []
    sweep, runs, per_task, aggregate = inputs
    methods = list(aggregate)
    tasks = list(dict.fromkeys(r["task"] for r in runs))
    n_seeds = min(int(r["n_seeds"]) for r in per_task.values())
    iqm = {m: float(aggregate[m]["iqm"]) for m in methods}
    ranked = sorted(methods, key=lambda m: -iqm[m])
    rows = []

    def add(claim: str, paper: str, ours: str, verdict: str) -> None:
        rows.append(
            {"paper's claim": claim, "paper": paper, "this sweep": ours, "verdict": verdict}
        )

    others = [m for m in methods if m != "sdtw+"]
    reads = {m: _separated(aggregate[m]) for m in others}
    if any(r == "no CI (1 seed)" for r in reads.values()):
        verdict = "open: one seed per task, no CI"
    elif ranked[0] == "sdtw+":
        verdict = (
            "reproduces"
            if all(r == "SDTW+ ahead" for r in reads.values())
            else "SDTW+ highest, not separated from "
            + ", ".join(m for m, r in reads.items() if r != "SDTW+ ahead")
        )
    else:
        behind = [m for m, r in reads.items() if r == "SDTW+ behind"]
        verdict = (
            "refuted: SDTW+ is behind " + ", ".join(behind)
            if behind
            else f"not reproduced: {ranked[0].upper()} higher, not separated"
        )
    add(
        "SDTW+ has the highest IQM success (Fig. 7)",
        "SDTW+ 0.917, highest of six methods",
        ", ".join(f"{m.upper()} {iqm[m]:.2f}" for m in ranked),
        verdict,
    )
    if "ot" in methods:
        ot = aggregate["ot"]
        add(
            "SDTW+ beats OT by 56.2 points (Fig. 7)",
            f"{PAPER_FIG7['sdtw+']:.3f} - {PAPER_FIG7['ot']:.3f} = 0.562",
            f"{iqm['sdtw+']:.2f} - {iqm['ot']:.2f} = {iqm['sdtw+'] - iqm['ot']:+.2f}; "
            f"P(SDTW+ > OT) {interval(ot['p_sdtw+_better'], ot['p_low'], ot['p_high'])}",
            {
                "SDTW+ ahead": "reproduces (in sign)",
                "SDTW+ behind": "refuted: OT ahead",
                "no CI (1 seed)": "open: one seed per task, no CI",
            }.get(reads["ot"], "not reproduced: not separated"),
        )
    for task in tasks:
        means = {m: float(per_task[(task, m)]["mean"]) for m in methods if (task, m) in per_task}
        best = max(means, key=lambda m: means[m])
        expected = PAPER_FIG8_BEST.get(task)
        if expected is None:
            continue
        ties = [m for m in means if means[m] == means[best]]
        add(
            f"{task}: {expected.upper()} best (Fig. 8)",
            f"best: {expected.upper()}",
            "best: "
            + ", ".join(m.upper() for m in ties)
            + f" {means[best]:.2f}; "
            + ", ".join(f"{m.upper()} {v:.2f}" for m, v in means.items() if m not in ties),
            "same best (by the mean)" if expected in ties else f"other best ({'/'.join(ties)})",
        )
    drops = {
        m: {t: max(c) - c[-1] for t in tasks if (c := _mean_curve(sweep, runs, t, m))}
        for m in methods
    }
    degrading = {m: [t for t, d in drops[m].items() if d >= DEGRADE_DROP] for m in methods}
    add(
        "DTW+ degrades during training on 4/6 tasks (Fig. 8)",
        "DTW+ on 4/6",
        "; ".join(f"{m.upper()} on {len(degrading[m])}/{len(tasks)}" for m in methods),
        "reproduces"
        if len(degrading.get("dtw+", [])) >= 4
        else f"not reproduced: DTW+ on {len(degrading.get('dtw+', []))}/{len(tasks)}",
    )
    mean_drop = {m: sum(drops[m].values()) / len(drops[m]) for m in methods}
    steadiest = min(methods, key=lambda m: mean_drop[m])
    add(
        "SDTW+ trains more stably than the baselines (Sec. 4.3)",
        "qualitative (Fig. 8 curves)",
        "mean drop from the curve's peak: "
        + ", ".join(f"{m.upper()} {mean_drop[m]:.2f}" for m in methods),
        "reproduces" if steadiest == "sdtw+" else f"not reproduced: {steadiest.upper()} steadiest",
    )
    for row in rows:
        row["seeds per task"] = str(n_seeds)
    return rows


def humanoid_budget_rows(root: str | Path, name: str = "humanoid-cpu") -> list[dict[str, str]]:
    """Seeds per task at which the IQM gap SDTW+ - method would leave its 95% CI, if real.

    The gap's CI half-width is taken as sqrt(h_SDTW+^2 + h_method^2) from the two IQM CIs at
    today's ``n`` seeds per task (the fewer of the two methods' seeds, as the aggregate used),
    shrinking like 1/sqrt(n): the gap clears it at ``n * (half-width / |gap|)^2`` seeds. An
    estimate for planning, not a power analysis. ``name``: the sweep under ``results/``.
    """
    inputs = _sweep_inputs(root, name)
    if inputs is None:
        return []
    _, _, _, aggregate = inputs
    if "sdtw+" not in aggregate or not aggregate["sdtw+"]["iqm_low"]:
        return []

    def half(row: dict[str, str]) -> float:
        return (float(row["iqm_high"]) - float(row["iqm_low"])) / 2

    ref = aggregate["sdtw+"]
    rows = []
    for method, row in aggregate.items():
        if method == "sdtw+":
            continue
        n = min(int(ref["runs_per_task"]), int(row["runs_per_task"]))
        gap = float(ref["iqm"]) - float(row["iqm"])
        width = (half(ref) ** 2 + half(row) ** 2) ** 0.5
        needed = n * (width / abs(gap)) ** 2 if gap else float("inf")
        rows.append(
            {
                "method": method,
                "IQM gap SDTW+ - method": f"{gap:+.2f}",
                "seeds per task now": str(n),
                "gap CI half-width now": f"{width:.2f}",
                "seeds per task to separate": (
                    f"{max(n, round(needed))}" if needed < 1000 else "> 1000"
                ),
            }
        )
    return rows


#: The encoders compared in the README (``seqreward encoder eval --out`` JSONs and training
#: ``metrics.csv`` copied to docs/visual/): what each row is; the numbers come from the files.
ENCODER_EVALS = [
    {
        "encoder": "cnn, first shipped (128 px, full view, reflective; crop 0.75 -> 64)",
        "trained on": "seed 0, 9k frames: 3 kinds",
        "evaluated on": "test split of its dataset",
        "eval": "eval_cnn64.json",
        "metrics": "metrics_cnn64.csv",
        "training": "2 threads",
    },
    {
        "encoder": "resnet18, no pretraining (same frames)",
        "trained on": "seed 0, 9k frames: 3 kinds",
        "evaluated on": "test split of its dataset",
        "eval": "eval_resnet18_64.json",
        "metrics": "metrics_resnet18_64.csv",
        "training": "3 + 1 epochs, shared CPU",
    },
    {
        "encoder": "cnn, first shipped",
        "trained on": "seed 0, 9k frames: 3 kinds",
        "evaluated on": "fresh set, seed 31 (postures included)",
        "eval": "eval_cnn64_first_heldout_s31.json",
    },
    {
        "encoder": "cnn v2 (64 px, view 0.75, fast scene; --shift 3 --arm-weight 3)",
        "trained on": "seed 7, 20k frames: 4 kinds",
        "evaluated on": "test split of its dataset",
        "eval": "eval_cnn64_v2.json",
        "metrics": "metrics_cnn64_v2.csv",
        "training": "1 thread",
    },
    {
        "encoder": "cnn v2",
        "trained on": "seed 7, 20k frames: 4 kinds",
        "evaluated on": "fresh set, seed 31 (same poses as above)",
        "eval": "eval_cnn64_v2_heldout_s31.json",
    },
    {
        "encoder": "cnn v3, shipped as front (v2's flags, 3x the data, 15 epochs)",
        "trained on": "seed 8, 60k frames: 4 kinds",
        "evaluated on": "test split of its dataset",
        "eval": "eval_cnn64_v3.json",
        "metrics": "metrics_cnn64_v3.csv",
        "training": "1 thread, a sweep on both cores",
    },
    {
        "encoder": "cnn v3, shipped as front",
        "trained on": "seed 8, 60k frames: 4 kinds",
        "evaluated on": "fresh set, seed 31 (same poses as above)",
        "eval": "eval_cnn64_v3_heldout_s31.json",
    },
    {
        "encoder": "cnn v4, default (front+top: two views; v3's flags, 20 epochs)",
        "trained on": "v3's poses (seed 8), front and top views",
        "evaluated on": "test split of its dataset",
        "eval": "eval_cnn64_v4.json",
        "metrics": "metrics_cnn64_v4.csv",
        "training": "2 threads, idle machine",
    },
    {
        "encoder": "cnn v4, default (front+top)",
        "trained on": "v3's poses (seed 8), front and top views",
        "evaluated on": "fresh set, seed 31 (same poses as above)",
        "eval": "eval_cnn64_v4_heldout_s31.json",
    },
    {
        "encoder": "cnn v3, shipped as front",
        "trained on": "seed 8, 60k frames: 4 kinds",
        "evaluated on": "fresh set, seed 31, 10x (holds the set above; frames/s beside a sweep)",
        "eval": "eval_cnn64_v3_heldout_s31_15k.json",
    },
    {
        "encoder": "cnn v4, default (front+top)",
        "trained on": "v3's poses (seed 8), front and top views",
        "evaluated on": "fresh set, seed 31, 10x (holds the set above; frames/s beside a sweep)",
        "eval": "eval_cnn64_v4_heldout_s31_15k.json",
    },
]


def _error_cell(evaluation: dict, key: str) -> str:
    """A mean error with its CI over test rollouts when the eval JSON has one (newer evals)."""
    low, high = evaluation.get(f"{key}_ci", ("", ""))
    return interval(str(evaluation[key]), str(low), str(high))


def encoder_rows(root: str | Path) -> list[dict[str, str]]:
    """The encoder comparison table from the eval JSONs and training metrics in docs/visual/."""
    visual = Path(root) / "docs" / "visual"
    rows = []
    for entry in ENCODER_EVALS:
        if not (visual / entry["eval"]).is_file():
            continue
        e = json.loads((visual / entry["eval"]).read_text())
        train_time = "-"
        if entry.get("metrics") and (visual / entry["metrics"]).is_file():
            seconds = float(_read_csv(visual / entry["metrics"])[-1]["seconds"])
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


#: Reward-fidelity runs (``seqreward encoder fidelity --out``, summary JSON copied to
#: docs/visual/) -> (encoder label, the per-rollout CSV of the same rollouts, rollouts label).
FIDELITY_RUNS = {
    "fidelity.json": ("first shipped", "fidelity.csv", "rollouts before postures"),
    "fidelity_first_current_rollouts.json": (
        "first shipped",
        "fidelity_v2.csv",
        "current rollouts",
    ),
    "fidelity_v2.json": ("v2", "fidelity_v2.csv", "current rollouts"),
    "fidelity_v3.json": ("v3 (front)", "fidelity_v3.csv", "current rollouts"),
    "fidelity_v4.json": ("v4 (front+top), default", "fidelity_v4.csv", "current rollouts"),
}

#: (reward, uncertainty) rows of the fidelity table: label -> the summary JSON's key parts.
FIDELITY_ROWS = {
    ("SDTW+", "none"): ("sdtw+", "none"),
    ("SDTW+", "eq. 5 (scaled distance)"): ("sdtw+", "distance"),
    ("SDTW+", "confidence x reward"): ("sdtw+", "reward"),
    ("SDTW (no bonus)", "none"): ("sdtw", "none"),
    ("SDTW (no bonus)", "eq. 5"): ("sdtw", "distance"),
}


def fidelity_rows(root: str | Path) -> list[dict[str, str]]:
    """Mean Spearman correlation of visual- and state-distance rewards, per encoder and subset."""
    visual = Path(root) / "docs" / "visual"
    runs = []  # (encoder, rollouts label, summary) of each fidelity run on disk, read once
    for name, (encoder, rollouts_csv, rollouts) in FIDELITY_RUNS.items():
        if not (visual / name).is_file():
            continue
        fell = {r["rollout"]: r["fell"] == "True" for r in _read_csv(visual / rollouts_csv)}
        falls = sum(fell.values())
        label = f"{rollouts} ({len(fell) - falls} standing, {falls} fall)"
        runs.append((encoder, label, json.loads((visual / name).read_text())))
    rows = []
    for (reward, uncertainty), (method, mode) in FIDELITY_ROWS.items():
        for encoder, label, summary in runs:
            row = {"reward": reward, "uncertainty": uncertainty, "encoder": encoder}
            row["rollouts"] = label
            for subset in ("standing", "fell", "all"):
                row[subset] = f"{summary[f'spearman_{method}_{mode}_{subset}_mean']:.3f}"
            rows.append(row)
    return rows


#: Fidelity with one part of the encoder's error taken out (``encoder fidelity --oracle``): the
#: same rollouts as ``fidelity_v3.json`` -> label.
FIDELITY_ORACLE_RUNS = {
    "fidelity_v3.json": "v3 as trained",
    "fidelity_v3_oracle_depth.json": "v3, depth error taken out (--oracle depth)",
    "fidelity_v3_oracle_image_plane.json": "v3, image-plane error taken out (--oracle image-plane)",
    "fidelity_v4.json": "v4 (front+top: a top camera sees the front camera's depth) as trained",
}


def fidelity_oracle_rows(root: str | Path) -> list[dict[str, str]]:
    """Where accuracy would pay: the fidelity of plain rewards (no uncertainty) when the
    encoder's depth or image-plane error is replaced by the truth."""
    visual = Path(root) / "docs" / "visual"
    rows = []
    for name, label in FIDELITY_ORACLE_RUNS.items():
        if not (visual / name).is_file():
            continue
        summary = json.loads((visual / name).read_text())

        def spearman(method: str, subset: str, stat: str, summary: dict = summary) -> str:
            return f"{summary[f'spearman_{method}_none_{subset}_{stat}']:.3f}"

        rows.append(
            {
                "encoder": label,
                "SDTW, standing: mean": spearman("sdtw", "standing", "mean"),
                "SDTW, standing: median": spearman("sdtw", "standing", "median"),
                "SDTW+, standing: mean": spearman("sdtw+", "standing", "mean"),
                "SDTW, all rollouts: mean": spearman("sdtw", "all", "mean"),
            }
        )
    return rows if len(rows) > 1 else []


#: The learning-from-video experiment (issue 12, part 3): sweep directory -> row label prefix.
#: The state-distance SDTW+ comes from the six-task sweep, the same algorithm and seeds.
VISUAL_SWEEPS = {
    "results/visual-cpu": "visual",
    "results/visual-cpu-confidence": "visual, confidence x reward",
    "results/visual-front-top": "visual, front+top encoder",
    "results/visual-front-top-confidence": "visual, front+top encoder, confidence x reward",
    "results/visual-front-top-gated": "visual, front+top encoder, gated bonus",
    "results/humanoid-cpu": "state",
}


#: The state sweep's budget: the from-video rows also show their success there.
EQUAL_BUDGET = 100_000


def _success_at(run: Path, step: int) -> float | None:
    """A run's ordered success at its first evaluation at or past ``step`` (None: none yet)."""
    if not (run / "metrics.csv").is_file():
        return None
    for row in _read_csv(run / "metrics.csv"):
        if int(row["step"]) >= step:
            return float(row["success"])
    return None


def visual_sweep_rows(root: str | Path) -> list[dict[str, str]]:
    """Learning from video over tasks x seeds beside the state distance (``results/visual-cpu``).

    One row per (task, reward): the seed mean of the success at 100k steps (the state sweep's
    budget), the mean over seeds of the final success, of the mean of the last three evaluations
    and of the standing-aware final score (each with its 95% bootstrap CI), and how many seeds
    end with the last-three mean at >= 0.9 (the issue's goal). Only the
    tasks of ``results/visual-cpu`` appear, and from the state sweep only SDTW+.
    """
    root = Path(root)
    if not (root / "results" / "visual-cpu" / "per_task.csv").is_file():
        return []
    tasks: list[str] = []
    rows = []
    for name, label in VISUAL_SWEEPS.items():
        sweep = root / name
        if not (sweep / "per_task.csv").is_file():
            continue
        per_task = _read_csv(sweep / "per_task.csv")
        runs = _read_csv(sweep / "summary.csv")
        if not tasks:
            tasks = list(dict.fromkeys(r["task"] for r in per_task))
        cells = dict.fromkeys((r["task"], r["method"]) for r in per_task)
        for task, method in cells:
            if task not in tasks or (label == "state" and method != "sdtw+"):
                continue
            score = {r["score"]: r for r in per_task if r["task"] == task and r["method"] == method}

            def cell(name: str, score: dict = score) -> str:
                r = score.get(name)
                return interval(r["mean"], r["ci_low"], r["ci_high"]) if r else "-"

            cell_runs = [r for r in runs if r["task"] == task and r["reward"] == method]
            last3 = [float(r["last3_success"]) for r in cell_runs if r["last3_success"]]
            at_100k = [
                _success_at(sweep / r["path"], EQUAL_BUDGET) for r in cell_runs if r.get("path")
            ]
            at_100k = [v for v in at_100k if v is not None]
            final = score["final_success"]
            if method != "roboclip":
                reward = f"{method} ({label})"
            else:  # a video reward: only the encoder, if not the first sweep's, needs naming
                reward = "roboclip" if label == "visual" else f"roboclip ({label.split(', ')[-1]})"
            rows.append(
                {
                    "task": task,
                    "reward": reward,
                    "seeds": final["n_seeds"],
                    "success at 100k": f"{sum(at_100k) / len(at_100k):.2f}" if at_100k else "-",
                    "final success": cell("final_success"),
                    "last-3 success": cell("last3_success"),
                    "seeds with last-3 >= 0.9": f"{sum(v >= 0.9 for v in last3)}/{len(last3)}",
                    "standing success (final)": cell("final_standing_success"),
                    "floor": f"{float(final['floor']):.1f}" if final["floor"] else "-",
                    "steps": f"{round(int(final['steps']) / 1000)}k",
                }
            )
    return sorted(rows, key=lambda r: tasks.index(r["task"]))


#: Fig. 8's per-task reading for the two from-video tasks (SDTW+ against the baselines run here).
PAPER_VISUAL_TASKS = {
    "left-arm-out": "SDTW+ best of all methods",
    "left-arm-up": "SDTW+ second, slightly behind DTW+ (not run here)",
}


#: The seeds issue 12's goal names ("2 of 3 seeds"); later seeds are reported beside it.
ISSUE_SEEDS = (9, 1, 2)


def visual_claim_rows(root: str | Path, sweep: str = "visual-cpu") -> list[dict[str, str]]:
    """The paper's claims about learning from video checked on ``results/<sweep>`` (its Figs.
    7-8 use the visual distance), then the issue's goal.

    Aggregate claims go by the IQM over tasks x seeds and P(SDTW+ > method) with rliable's CI
    (reproduced only when the CI excludes 0.5); per-task claims by the seed mean of the final
    success, whose CIs are in ``from_video_sweep.csv``.
    """
    inputs = _sweep_inputs(root, sweep)
    if inputs is None:
        return []
    _, runs, per_task, aggregate = inputs
    methods = list(aggregate)
    if "sdtw+" not in methods:
        return []
    iqm = {m: float(aggregate[m]["iqm"]) for m in methods}
    rows = []

    def add(claim: str, paper: str, ours: str, verdict: str) -> None:
        rows.append(
            {"paper's claim": claim, "paper": paper, "this sweep": ours, "verdict": verdict}
        )

    def against(method: str) -> str:
        p = aggregate[method]
        return (
            f"IQM SDTW+ {iqm['sdtw+']:.2f}, {method.upper()} {iqm[method]:.2f}; P(SDTW+ > "
            f"{method.upper()}) {interval(p['p_sdtw+_better'], p['p_low'], p['p_high'])}"
        )

    reading = {
        "SDTW+ ahead": "reproduces",
        "SDTW+ behind": "refuted: SDTW+ behind",
        "no CI (1 seed)": "open: one seed per task, no CI",
    }
    if "ot" in methods:
        add(
            "SDTW+ beats OT, from video (Fig. 7)",
            f"{PAPER_FIG7['sdtw+']:.3f} against {PAPER_FIG7['ot']:.3f}",
            against("ot"),
            reading.get(_separated(aggregate["ot"]), "not reproduced: not separated"),
        )
    if "roboclip" in methods:
        lowest = min(methods, key=lambda m: iqm[m])
        separated = _separated(aggregate["roboclip"])
        if lowest != "roboclip":
            verdict = f"not reproduced: {lowest.upper()} lowest"
        elif separated == "SDTW+ ahead":
            verdict = "reproduces"
        else:
            verdict = reading.get(separated, "lowest, not separated from SDTW+")
        add(
            "RoboCLIP has the worst performance (Sec. 4.3)",
            "lowest of six methods",
            against("roboclip") + f"; lowest IQM: {lowest.upper()}",
            verdict,
        )
    for task, paper in PAPER_VISUAL_TASKS.items():
        means = {m: float(per_task[(task, m)]["mean"]) for m in methods if (task, m) in per_task}
        if "sdtw+" not in means or len(means) < 2:
            continue
        others = [m for m in means if m != "sdtw+"]
        behind = [m.upper() for m in others if means["sdtw+"] <= means[m]]
        seeds = min(int(per_task[(task, m)]["n_seeds"]) for m in means)
        verdict = (
            "same (by the mean)"
            if not behind
            else "not reproduced: " + ", ".join(behind) + " at or above SDTW+"
        )
        ranked = sorted(means.items(), key=lambda item: -item[1])
        add(
            f"{task}: SDTW+ above the other methods run here (Fig. 8)",
            paper,
            ", ".join(f"{m.upper()} {v:.2f}" for m, v in ranked),
            verdict if seeds > 1 else f"open: one seed so far ({verdict})",
        )
    last3 = {
        int(r["seed"]): float(r["last3_success"])
        for r in runs
        if r["task"] == "left-arm-out" and r["reward"] == "sdtw+" and r["last3_success"]
    }
    goal = {seed: v for seed, v in last3.items() if seed in ISSUE_SEEDS}
    if goal:
        reached = sum(v >= 0.9 for v in goal.values())
        ours = "last-3 per seed: " + ", ".join(f"{v:.2f}" for v in goal.values())
        if len(last3) > len(goal):  # more seeds than the issue's: the same bar over all of them
            ours += (
                f"; all {len(last3)} seeds: {sum(v >= 0.9 for v in last3.values())} >= 0.9 "
                f"(mean {sum(last3.values()) / len(last3):.2f})"
            )
        add(
            "issue 12: visual SDTW+ last-3 success >= 0.9 on >= 2 of 3 left-arm-out seeds",
            "-",
            ours,
            ("met" if reached >= 2 else "open" if reached + 3 - len(goal) >= 2 else "not met")
            + f" ({reached}/{len(goal)} seeds)",
        )
    return rows


def inspect_return_rows(
    root: str | Path,
    sweep: str = "visual-cpu",
    task: str = "left-arm-out",
    methods: tuple[str, ...] = ("sdtw+",),
    prefix: str = "",
) -> list[dict[str, str]]:
    """Does the visual reward rank the final policies as the state reward does? One row per
    final policy of ``results/<sweep>`` on ``task`` trained with one of ``methods``: its success
    and the SDTW+ return of its final rollout (``rollout_frames.npz`` through the encoder,
    ``rollout_geom_xpos.npy`` through the state distance), from the per-step rewards
    ``seqreward inspect`` wrote, copied to
    ``docs/visual/inspect/<prefix><task>_<method>_seed<k>_{visual,state}.csv``. With more than
    one method a column names the reward each policy was trained with."""
    root = Path(root)
    inspect = root / "docs" / "visual" / "inspect"
    rows = []
    for method in methods:
        runs = root / "results" / sweep / "runs" / task / method
        for visual in sorted(inspect.glob(f"{prefix}{task}_{method}_seed*_visual.csv")):
            seed = visual.name.split("_seed")[1].split("_")[0]
            state = inspect / visual.name.replace("_visual.csv", "_state.csv")
            summary = runs / f"crossq-seed{seed}" / "summary.json"
            if not state.is_file() or not summary.is_file():
                continue
            run = json.loads(summary.read_text())
            visual_return = sum(float(r["sdtw+"]) for r in _read_csv(visual))
            state_return = sum(float(r["sdtw+"]) for r in _read_csv(state))
            rows.append(
                {
                    **({"trained with": method} if len(methods) > 1 else {}),
                    "seed": seed,
                    "final success": f"{run['final_success']:.2f}",
                    "last-3 success": f"{run['last3_success']:.2f}",
                    "SDTW+ return, visual": f"{visual_return:.0f}",
                    "SDTW+ return, state": f"{state_return:.0f}",
                }
            )
    return sorted(rows, key=lambda r: -float(r["final success"]))


#: CSVs derived from committed records (path relative to the repository root -> rows builder;
#: a builder whose records do not exist yet returns no rows, and its CSV is left alone).
DERIVED: dict[str, Callable[[Path], list[dict[str, str]]]] = {
    "docs/humanoid_runs/runs.csv": humanoid_runs_rows,
    "docs/nav/ten_seeds.csv": nav_ten_seed_rows,
    "docs/visual/from_video.csv": from_video_rows,
    "docs/humanoid/six_tasks_success.csv": humanoid_sweep_rows,
    "docs/humanoid/six_tasks_standing.csv": lambda root: humanoid_sweep_rows(
        root, "final_standing_success"
    ),
    "docs/humanoid/six_tasks_claims.csv": humanoid_claim_rows,
    "docs/humanoid/six_tasks_budget.csv": humanoid_budget_rows,
    "docs/visual/from_video_sweep.csv": visual_sweep_rows,
    "docs/visual/from_video_claims.csv": visual_claim_rows,
    "docs/visual/from_video_claims_front_top.csv": lambda root: visual_claim_rows(
        root, "visual-front-top"
    ),
    "docs/visual/from_video_budget_front_top.csv": lambda root: humanoid_budget_rows(
        root, "visual-front-top"
    ),
    "docs/visual/inspect_returns.csv": inspect_return_rows,
    "docs/visual/inspect_returns_front_top.csv": lambda root: inspect_return_rows(
        root, "visual-front-top", "left-arm-up", ("sdtw+", "ot"), prefix="front-top_"
    ),
    "docs/visual/encoders.csv": encoder_rows,
    "docs/visual/fidelity_summary.csv": fidelity_rows,
    "docs/visual/fidelity_oracle.csv": fidelity_oracle_rows,
}


def csv_text(rows: list[dict[str, str]]) -> str:
    """The CSV file :func:`seqreward.io.write_csv` writes for ``rows``."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\r\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def stale_derived(root: str | Path) -> list[str]:
    """Derived CSVs (:data:`DERIVED`) that differ from what their records give today."""
    root = Path(root)
    stale = []
    for name, build in DERIVED.items():
        rows = build(root)
        path = root / name
        if rows and (not path.is_file() or path.read_bytes().decode() != csv_text(rows)):
            stale.append(name)
    return stale


__all__ = [
    "DERIVED",
    "csv_text",
    "encoder_rows",
    "fidelity_rows",
    "from_video_rows",
    "humanoid_budget_rows",
    "humanoid_claim_rows",
    "humanoid_runs_rows",
    "humanoid_sweep_rows",
    "markdown_table",
    "nav_ten_seed_rows",
    "render_tables",
    "stale_derived",
    "stale_tables",
    "visual_sweep_rows",
]
