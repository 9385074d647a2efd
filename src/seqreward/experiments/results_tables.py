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
    methods = list(dict.fromkeys(r["method"] for r in every))  # the same columns for every score
    if (sweep / "sweep.json").is_file():  # in the sweep file's order
        order = json.loads((sweep / "sweep.json").read_text()).get("rewards", [])
        methods.sort(key=lambda m: order.index(m) if m in order else len(order))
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
    "from_video_rows",
    "humanoid_runs_rows",
    "humanoid_sweep_rows",
    "markdown_table",
    "nav_ten_seed_rows",
    "render_tables",
    "stale_derived",
    "stale_tables",
]
