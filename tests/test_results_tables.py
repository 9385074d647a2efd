"""Results tables: the generic renderers on hand-made records, and the repository's own tables.

Every expected cell below is computed by hand from the records the test writes.
"""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest
import yaml

from seqreward.io import write_csv

ROOT = Path(__file__).resolve().parent.parent
# The table builders render this repository's pages and are not installed: they live beside
# scripts/render-results.py, in scripts/results_tables/.
sys.path.insert(0, str(ROOT / "scripts"))
from results_tables import (  # noqa: E402
    csv_text,
    derive,
    load_tables,
    markdown_table,
    pages,
    render_tables,
    stale_derived,
    stale_tables,
    write_derived,
)
from results_tables.audits import (  # noqa: E402
    inspect_return_rows,
    miss_kind_rows,
    policy_audit_rows,
    policy_return_rows,
)
from results_tables.budget import budget_rows  # noqa: E402
from results_tables.claims import claim_rows  # noqa: E402
from results_tables.records import (  # noqa: E402
    encoder_rows,
    fidelity_rows,
    json_column_rows,
    record_curve_rows,
    run_record_rows,
)
from results_tables.sweep_rows import (  # noqa: E402
    method_rows,
    score_rows,
    seed_budget_rows,
    sweep_cell_rows,
    task_rows,
)
from results_tables.tuning import tuning_rows  # noqa: E402

PER_TASK = "setting,score,task,method,n_seeds,seeds,mean,ci_low,ci_high,floor,steps\n"
AGGREGATE = (
    "setting,score,method,tasks,runs_per_task,iqm,iqm_low,iqm_high,p_sdtw+_better,p_low,p_high\n"
)


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _render_script():
    spec = importlib.util.spec_from_file_location(
        "render_results", ROOT / "scripts/render-results.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --------------------------------------------------------------------------------------------
# Markdown tables
# --------------------------------------------------------------------------------------------


def test_csv_text_is_what_write_csv_writes(tmp_path):
    rows = [{"a": "1", "b": "x,y"}, {"a": "2", "b": ""}]
    write_csv(tmp_path / "r.csv", rows, ["a", "b"])
    assert (tmp_path / "r.csv").read_bytes().decode() == csv_text(rows)


def test_a_table_is_rendered_from_its_csv_and_a_stale_one_is_found(tmp_path):
    (tmp_path / "r.csv").write_text("method,success,note\nsdtw+,1.00,a|b\not,0.50,\n")
    text = "intro\n<!-- results-table: r.csv -->\n| old |\n<!-- /results-table -->\nend\n"
    assert stale_tables(text, tmp_path) == ["r.csv"]
    rendered = render_tables(text, tmp_path)
    assert rendered == (
        "intro\n<!-- results-table: r.csv -->\n"
        "| method | success | note |\n|---|---|---|\n"
        "| sdtw+ | 1.00 | a\\|b |\n| ot | 0.50 |  |\n"
        "<!-- /results-table -->\nend\n"
    )
    assert stale_tables(rendered, tmp_path) == []
    (tmp_path / "r.csv").write_text("method,success,note\nsdtw+,0.90,\not,0.50,\n")
    assert stale_tables(rendered, tmp_path) == ["r.csv"]


def test_columns_select_and_order_and_unknown_ones_are_named(tmp_path):
    (tmp_path / "r.csv").write_text("a,b,c\n1,2,3\n")
    assert markdown_table(tmp_path / "r.csv", ["c", "a"]) == "| c | a |\n|---|---|\n| 3 | 1 |\n"
    text = "<!-- results-table: r.csv columns=b -->\n<!-- /results-table -->"
    assert render_tables(text, tmp_path) == (
        "<!-- results-table: r.csv columns=b -->\n| b |\n|---|\n| 2 |\n<!-- /results-table -->"
    )
    with pytest.raises(ValueError, match=r"no column\(s\) \['z'\]"):
        markdown_table(tmp_path / "r.csv", ["z"])
    with pytest.raises(FileNotFoundError, match="regenerate"):
        markdown_table(tmp_path / "missing.csv")


def test_pages_are_found_by_glob_once_each(tmp_path):
    for name in ("README.md", "pages/b.md", "pages/a.md", "pages/notes.txt"):
        _write(tmp_path / name, "")
    found = pages(["README.md", "pages/*.md", "pages/a.md", "none/*.md"], tmp_path)
    assert found == [tmp_path / "README.md", tmp_path / "pages/a.md", tmp_path / "pages/b.md"]


# --------------------------------------------------------------------------------------------
# Sweeps
# --------------------------------------------------------------------------------------------


def test_task_rows_pivot_the_report_and_add_published_numbers(tmp_path):
    sweep = tmp_path / "s"
    _write(
        sweep / "per_task.csv",
        PER_TASK
        + "crossq,final_success,left-arm-out,sdtw+,2,9 1,0.75,0.5,1.0,0.5,100800\n"
        + "crossq,final_success,left-arm-out,ot,1,9,0.5,,,0.5,100800\n"
        + "crossq,final_standing_success,left-arm-out,sdtw+,2,9 1,0.25,0.0,0.5,0.5,100800\n",
    )
    _write(
        sweep / "aggregate.csv",
        AGGREGATE
        + "crossq,final_success,sdtw+,1,2,0.75,0.5,1.0,,,\n"
        + "crossq,final_success,ot,1,1,0.5,,,0.75,0.5,1.0\n",
    )
    _write(sweep / "sweep.json", '{"rewards": ["ot", "sdtw+"]}')
    paper = {"label": "paper", "values": {"sdtw+": "0.917"}, "otherwise": "below"}
    rows = task_rows(sweep, iqm_label="IQM here", paper=paper)
    assert list(rows[0]) == ["task", "ot", "sdtw+", "floor"]  # the sweep file's order
    assert rows == [
        {
            "task": "left-arm-out",
            "ot": "0.50 (n=1)",
            "sdtw+": "0.75 [0.50, 1.00] (n=2)",
            "floor": "0.5",
        },
        {"task": "IQM here", "ot": "0.50", "sdtw+": "0.75 [0.50, 1.00]", "floor": ""},
        {"task": "P(SDTW+ > method)", "ot": "0.75 [0.50, 1.00]", "sdtw+": "-", "floor": ""},
        {"task": "paper", "ot": "below", "sdtw+": "0.917", "floor": ""},
    ]
    standing = task_rows(sweep, "final_standing_success")
    assert standing[0] == {
        "task": "left-arm-out",
        "ot": "-",
        "sdtw+": "0.25 [0.00, 0.50] (n=2)",
        "floor": "0.5",
    }
    assert [r["task"] for r in standing] == ["left-arm-out", "IQM", "P(SDTW+ > method)"]
    assert task_rows(tmp_path / "not-reported") == []


def test_task_rows_read_a_fresh_report_of_an_env_without_a_floor(tmp_path):
    """The report writes no floor column for an env that declares none (Meta-World); the
    comparison table is built from such a report of the committed button-press records, and
    each cell is the mean of its runs' own summaries. (The committed per_task.csv predates the
    change and has the column: before the fix, re-reporting results/metaworld-cpu made the
    table builder fail with KeyError 'floor'.)"""
    import shutil

    from seqreward.cli import main

    records = ROOT / "results" / "metaworld-cpu"
    shutil.copytree(records / "runs" / "button-press", tmp_path / "runs" / "button-press")
    shutil.copy(records / "sweep.json", tmp_path / "sweep.json")
    assert main(["report", str(tmp_path)]) == 0
    assert "floor" not in (tmp_path / "per_task.csv").read_text().splitlines()[0]
    rows = task_rows(tmp_path, score="final_success_steps")
    (task,) = [r for r in rows if r["task"] == "button-press"]
    assert "floor" not in task
    for method in ("orca", "ot"):
        runs = sorted((tmp_path / "runs" / "button-press" / method).glob("*/summary.json"))
        scores = [json.loads(p.read_text())["final_success_steps"] for p in runs]
        assert task[method].startswith(f"{sum(scores) / len(scores):.2f} [")
        assert task[method].endswith(f"(n={len(scores)})")
    # methods= keeps a comparison's own columns (a baseline with fewer tasks stays out)
    only = task_rows(tmp_path, score="final_success_steps", methods=["ot", "orca"])
    assert all(set(row) == {"task", "orca", "ot"} for row in only)


def test_task_rows_set_published_numbers_per_task_beside_the_means_over_tasks(tmp_path):
    # No standing floor (Meta-World): no floor column. ORCA has both tasks, SDTW+ only one.
    sweep = tmp_path / "s"
    _write(
        sweep / "per_task.csv",
        PER_TASK
        + "crossq,final_success_steps,button-press,sdtw+,3,0 1 2,1.0,0.0,3.0,,150000\n"
        + "crossq,final_success_steps,button-press,orca,3,0 1 2,9.0,5.0,12.0,,150000\n"
        + "crossq,final_success_steps,door-close,orca,1,0,20.0,,,,150000\n",
    )
    _write(sweep / "aggregate.csv", AGGREGATE)
    _write(sweep / "sweep.json", '{"rewards": ["sdtw+", "orca"]}')
    published = {
        "label": "authors",
        "tasks": {"button-press": {"orca": 14.3}, "door-close": {"orca": 31.7, "sdtw+": 2}},
    }
    rows = task_rows(
        sweep, "final_success_steps", published=published, mean_label="mean over tasks"
    )
    assert rows[:6] == [
        {
            "task": "button-press",
            "sdtw+": "1.00 [0.00, 3.00] (n=3)",
            "orca": "9.00 [5.00, 12.00] (n=3)",
        },
        {"task": "button-press, authors", "sdtw+": "-", "orca": "14.30"},
        {"task": "door-close", "sdtw+": "-", "orca": "20.00 (n=1)"},
        {"task": "door-close, authors", "sdtw+": "2.00", "orca": "31.70"},
        # (9 + 20) / 2; SDTW+ lacks door-close here, the authors' SDTW+ lacks button-press
        {"task": "mean over tasks", "sdtw+": "-", "orca": "14.50"},
        {"task": "mean over tasks, authors", "sdtw+": "-", "orca": "23.00"},
    ]
    assert [r["task"] for r in rows[6:]] == ["IQM", "P(SDTW+ > method)"]


def test_score_rows_put_several_scores_of_each_cell_side_by_side(tmp_path):
    sweep = tmp_path / "s"
    _write(
        sweep / "per_task.csv",
        PER_TASK
        + "crossq,final_success,left-arm-up,none,3,9 1 2,0.3667,0.3,0.4125,0.4,100800\n"
        + "crossq,final_ends_standing,left-arm-up,none,3,9 1 2,0.0,0.0,0.0,0.4,100800\n"
        + "crossq,final_success,left-arm-up,sdtw+,2,9 1,0.5,0.25,0.75,,100800\n",
    )
    _write(sweep / "sweep.json", '{"rewards": ["none", "sdtw+"]}')
    rows = score_rows(sweep, {"final_success": "success", "final_ends_standing": "ends up"})
    assert rows == [
        {
            "task": "left-arm-up",
            "method": "none",
            "success": "0.37 [0.30, 0.41]",
            "ends up": "0.00 [0.00, 0.00]",
            "seeds": "3",
            "floor": "0.4",
        },
        {
            "task": "left-arm-up",
            "method": "sdtw+",
            "success": "0.50 [0.25, 0.75]",
            "ends up": "-",  # no such score for this cell
            "seeds": "2",
            "floor": "-",
        },
    ]
    assert score_rows(tmp_path / "missing", {"final_success": "success"}) == []


def test_method_rows_give_each_task_and_the_soft_optimum(tmp_path):
    sweep = tmp_path / "nav"
    _write(
        sweep / "per_task.csv",
        PER_TASK
        + "ppo,final_success,a,ot,2,9 1,0.5,0.25,0.75,,100\n"
        + "ppo,final_success,a,sdtw+,2,9 1,1.0,1.0,1.0,,100\n"
        + "ppo,final_success,b,ot,2,9 1,0.25,0.0,0.5,,100\n"
        + "ppo,final_success,b,sdtw+,2,9 1,0.75,0.5,1.0,,100\n",
    )
    _write(
        sweep / "aggregate.csv",
        AGGREGATE
        + "ppo,final_success,ot,2,2,0.375,0.125,0.625,0.8,0.6,0.95\n"
        + "ppo,final_success,sdtw+,2,2,0.875,0.75,1.0,,,\n",
    )
    _write(
        sweep / "summary.csv",
        "task,reward,seed,final_success\n"
        "a,ot,9,1.0\na,ot,1,0.0\na,sdtw+,9,1.0\na,sdtw+,1,1.0\n"
        "b,ot,9,0.5\nb,ot,1,0.0\nb,sdtw+,9,1.0\nb,sdtw+,1,0.5\n",
    )
    _write(sweep / "sweep.json", '{"rewards": ["sdtw+", "ot"], "ent_coef": 0.25}')
    _write(
        tmp_path / "audit-a" / "soft.csv",
        "method,alpha,greedy_success\not,0.5,0.1\not,0.25,0.75\nsdtw+,0.25,1\n",
    )
    rows = method_rows(sweep, soft_optimum=tmp_path / "audit-{task}" / "soft.csv")
    assert rows == [
        {
            "method": "sdtw+",
            "a: mean [95% CI]": "1.00 [1.00, 1.00]",
            "a: seeds at 1.0": "2/2",
            "a: soft optimum": "1.00",
            "b: mean [95% CI]": "0.75 [0.50, 1.00]",
            "b: seeds at 1.0": "1/2",
            "b: soft optimum": "-",  # no audit of b
            "IQM [95% CI]": "0.88 [0.75, 1.00]",
            "P(SDTW+ > method)": "-",
        },
        {
            "method": "ot",
            "a: mean [95% CI]": "0.50 [0.25, 0.75]",
            "a: seeds at 1.0": "1/2",
            "a: soft optimum": "0.75",  # at the sweep's ent_coef, not 0.5
            "b: mean [95% CI]": "0.25 [0.00, 0.50]",
            "b: seeds at 1.0": "0/2",
            "b: soft optimum": "-",
            "IQM [95% CI]": "0.38 [0.12, 0.62]",
            "P(SDTW+ > method)": "0.80 [0.60, 0.95]",
        },
    ]
    plain = method_rows(sweep, iqm_column="IQM")
    assert list(plain[0]) == [
        "method",
        "a: mean [95% CI]",
        "a: seeds at 1.0",
        "b: mean [95% CI]",
        "b: seeds at 1.0",
        "IQM",
        "P(SDTW+ > method)",
    ]


def _claims_sweep(path, curves, p_ot=("0.9", "0.7", "1.0"), iqm_ot="0.5", ot_ci=("0.4", "0.6")):
    """A hand-built sweep: one task (left-arm-up), two seeds of SDTW+ and OT.

    ``curves[(method, seed)]`` lists ordered success at 20k, 40k, ... (plus one late evaluation
    between the last two, which the regular curve must skip).
    """
    summary = ["setting,task,reward,seed,final_success,last3_success,path"]
    for (method, seed), curve in curves.items():
        run = path / "runs" / "left-arm-up" / method / f"s{seed}"
        steps = [20_160 * (k + 1) for k in range(len(curve))]
        lines = [f"{s},{v}" for s, v in zip(steps, curve, strict=True)]
        lines.insert(-1, f"{steps[-2] + 5_000},0.0")  # a late evaluation, not on the curve
        _write(run / "metrics.csv", "step,success\n" + "\n".join(lines) + "\n")
        summary.append(
            f"crossq,left-arm-up,{method},{seed},{curve[-1]},{curve[-1]},{run.relative_to(path)}"
        )
    _write(path / "summary.csv", "\n".join(summary) + "\n")
    _write(
        path / "per_task.csv",
        PER_TASK
        + "crossq,final_success,left-arm-up,sdtw+,2,9 1,0.9,0.8,1.0,0.4,100800\n"
        + f"crossq,final_success,left-arm-up,ot,2,9 1,{iqm_ot},0.4,0.6,0.4,100800\n",
    )
    _write(
        path / "aggregate.csv",
        AGGREGATE
        + f"crossq,final_success,ot,1,2,{iqm_ot},{ot_ci[0]},{ot_ci[1]},"
        + ",".join(p_ot)
        + "\n"
        + "crossq,final_success,sdtw+,1,2,0.9,0.8,1.0,,,\n",
    )
    _write(path / "sweep.json", '{"rewards": ["sdtw+", "ot"], "eval_every": 20000}')
    return path


CLAIMS = [
    {"check": "highest-iqm", "claim": "top", "paper": "p1"},
    {"check": "iqm-gap", "method": "ot", "claim": "gap", "paper": "p2"},
    {"check": "iqm-gap", "method": "dtw", "claim": "not run", "paper": "-"},
    {
        "check": "best-per-task",
        "claim": "{task}: {best} best",
        "paper": "best: {best}",
        "best": {"left-arm-up": "dtw+", "other-task": "ot"},
    },
    {"check": "degrades", "claim": "OT degrades", "paper": "p3", "method": "ot", "at_least": 1},
    {
        "check": "degrades",
        "claim": "SDTW+ degrades",
        "paper": "p4",
        "method": "sdtw+",
        "at_least": 1,
    },
    {"check": "most-stable", "claim": "stable", "paper": "p5"},
]


def test_claims_against_another_reference_than_the_reports_are_computed_from_the_runs():
    """The Meta-World report's P columns are P(SDTW+ > method); ORCA's claims need P(ORCA >
    method): computed from the runs' summaries on the tasks every reward ran, and equal to a
    hand count over the committed records (the share of ORCA-method run pairs ORCA wins, ties
    half, per task, averaged over tasks) and the IQM to scipy's 25% trimmed mean. Before, the
    claims read the SDTW+ columns as if they were ORCA's."""
    import csv

    import numpy as np
    import scipy.stats

    sweep = ROOT / "results" / "metaworld-cpu"
    methods = ["sdtw+", "orca", "temporal-ot", "ot", "dtw"]
    claims = [{"check": "beats", "method": m, "claim": m, "paper": "-"} for m in methods[2:]]
    claims.insert(0, {"check": "highest-iqm", "claim": "top", "paper": "-"})
    rows = claim_rows(sweep, claims, score="final_success_steps", reference="orca", methods=methods)
    runs = list(csv.DictReader((sweep / "summary.csv").open()))
    scores: dict[tuple[str, str], list[float]] = {}
    for run in sorted(runs, key=lambda r: int(r["seed"])):
        scores.setdefault((run["task"], run["reward"]), []).append(
            float(run["final_success_steps"])
        )
    tasks = sorted({t for t, _ in scores if all((t, m) in scores for m in methods)})
    k = min(len(scores[t, m]) for t in tasks for m in methods)
    orca = np.array([scores[t, "orca"][:k] for t in tasks])
    top = rows[0]["this sweep"]
    assert top.startswith(f"ORCA {scipy.stats.trim_mean(orca.ravel(), 0.25):.2f},")
    for row in rows[1:]:
        method = row["paper's claim"]
        other = np.array([scores[t, method][:k] for t in tasks])
        wins = (orca[:, :, None] > other[:, None, :]) + 0.5 * (
            orca[:, :, None] == other[:, None, :]
        )
        p = wins.mean(axis=(1, 2)).mean()
        assert f"> {method.upper()}) {p:.2f} [" in row["this sweep"], row


def test_claims_are_checked_one_by_one_on_the_sweep(tmp_path):
    curves = {
        ("sdtw+", 9): [0.5, 0.9, 0.9],
        ("sdtw+", 1): [0.5, 0.9, 0.9],
        ("ot", 9): [0.4, 1.0, 0.5],  # OT's seed mean 0.4, 0.8, 0.5: 0.3 below its peak
        ("ot", 1): [0.4, 0.6, 0.5],
    }
    sweep = _claims_sweep(tmp_path / "s", curves)
    rows = claim_rows(sweep, CLAIMS, seeds_column="seeds")
    head = ["paper's claim", "paper", "this sweep", "verdict", "seeds"]
    assert [list(r.values()) for r in rows] == [
        ["top", "p1", "SDTW+ 0.90, OT 0.50", "reproduces", "2"],
        [
            "gap",
            "p2",
            "0.90 - 0.50 = +0.40; P(SDTW+ > OT) 0.90 [0.70, 1.00]",
            "reproduces (in sign)",
            "2",
        ],
        [
            "left-arm-up: DTW+ best",
            "best: DTW+",
            "best: SDTW+ 0.90; OT 0.50",
            "other best (sdtw+)",
            "2",
        ],
        ["OT degrades", "p3", "SDTW+ on 0/1; OT on 1/1", "reproduces", "2"],
        ["SDTW+ degrades", "p4", "SDTW+ on 0/1; OT on 1/1", "not reproduced: SDTW+ on 0/1", "2"],
        ["stable", "p5", "mean drop from the curve's peak: SDTW+ 0.00, OT 0.30", "reproduces", "2"],
    ]
    assert all(list(r) == head for r in rows)
    assert claim_rows(tmp_path / "not-reported", CLAIMS) == []
    assert claim_rows(sweep, CLAIMS, reference="dtw") == []  # the reference did not run
    with pytest.raises(ValueError, match="unknown claim check 'nope'"):
        claim_rows(sweep, [{"check": "nope"}])


@pytest.mark.parametrize(
    ("p_ot", "iqm_ot", "top", "gap"),
    [
        (
            ("0.6", "0.4", "0.8"),
            "0.5",
            "SDTW+ highest, not separated from ot",
            "not reproduced: not separated",
        ),
        (("0.2", "0.1", "0.3"), "0.5", "SDTW+ highest, not separated from ot", "refuted: OT ahead"),
        (("0.2", "0.1", "0.3"), "0.95", "refuted: SDTW+ is behind ot", "refuted: OT ahead"),
        (
            ("0.6", "0.4", "0.8"),
            "0.95",
            "not reproduced: OT higher, not separated",
            "not reproduced: not separated",
        ),
        (
            ("0.6", "", ""),
            "0.5",
            "open: one seed per task, no CI",
            "open: one seed per task, no CI",
        ),
    ],
)
def test_ranking_claims_read_the_ci_of_the_probability_of_improvement(
    tmp_path, p_ot, iqm_ot, top, gap
):
    flat = {(m, s): [0.5, 0.5, 0.5] for m in ("sdtw+", "ot") for s in (9, 1)}
    sweep = _claims_sweep(tmp_path, flat, p_ot=p_ot, iqm_ot=iqm_ot)
    verdicts = [r["verdict"] for r in claim_rows(sweep, CLAIMS[:2])]
    assert verdicts == [top, gap]


def test_seed_budget_extrapolates_the_gap_ci(tmp_path):
    flat = {(m, s): [0.5, 0.5, 0.5] for m in ("sdtw+", "ot") for s in (9, 1)}
    # IQM CIs of half-width 0.1 each: the gap 0.4 clears sqrt(0.02) = 0.14 already at 2 seeds
    assert seed_budget_rows(_claims_sweep(tmp_path / "a", flat)) == [
        {
            "method": "ot",
            "IQM gap SDTW+ - method": "+0.40",
            "seeds per task now": "2",
            "gap CI half-width now": "0.14",
            "seeds per task to separate": "2",
        }
    ]
    # half-widths 0.1 and 0.2: sqrt(0.05) = 0.22 against a gap of 0.1: 2 * (0.22 / 0.1)^2 = 10
    wide = _claims_sweep(tmp_path / "b", flat, iqm_ot="0.8", ot_ci=("0.6", "1.0"))
    (row,) = seed_budget_rows(wide)
    assert row["IQM gap SDTW+ - method"] == "+0.10" and row["gap CI half-width now"] == "0.22"
    assert row["seeds per task to separate"] == "10"
    # no gap: never separates
    same = _claims_sweep(tmp_path / "c", flat, iqm_ot="0.9")
    assert seed_budget_rows(same)[0]["seeds per task to separate"] == "> 1000"
    assert seed_budget_rows(tmp_path / "none") == []


def _video_sweep(path: Path) -> Path:
    _write(
        path / "per_task.csv",
        PER_TASK
        + "crossq,final_success,left-arm-out,sdtw+,3,9 1 2,0.9,0.8,1.0,0.5,201600\n"
        + "crossq,final_success,left-arm-out,ot,3,9 1 2,0.95,0.9,1.0,0.5,201600\n"
        + "crossq,final_success,left-arm-out,roboclip,3,9 1 2,0.4,0.3,0.5,0.5,201600\n"
        + "crossq,final_success,left-arm-up,sdtw+,3,9 1 2,0.8,0.7,0.9,0.4,201600\n"
        + "crossq,final_success,left-arm-up,ot,3,9 1 2,0.6,0.5,0.7,0.4,201600\n"
        + "crossq,final_success,left-arm-up,roboclip,3,9 1 2,0.3,0.2,0.4,0.4,201600\n",
    )
    _write(
        path / "aggregate.csv",
        AGGREGATE
        + "crossq,final_success,sdtw+,2,3,0.85,0.8,0.9,,,\n"
        + "crossq,final_success,ot,2,3,0.8,0.6,0.95,0.55,0.3,0.8\n"
        + "crossq,final_success,roboclip,2,3,0.35,0.3,0.4,0.95,0.9,1.0\n",
    )
    _write(
        path / "summary.csv",
        "task,reward,seed,last3_success\n"
        "left-arm-out,sdtw+,9,0.95\nleft-arm-out,sdtw+,1,0.85\nleft-arm-out,sdtw+,2,0.92\n",
    )
    return path


VIDEO_CLAIMS = [
    {"check": "beats", "method": "ot", "claim": "beats OT", "paper": "p"},
    {"check": "lowest", "method": "roboclip", "claim": "RoboCLIP lowest", "paper": "p"},
    {"check": "lowest", "method": "ot", "claim": "OT lowest", "paper": "p"},
    {
        "check": "leads-per-task",
        "claim": "{task}: SDTW+ above",
        "paper": {"left-arm-out": "best", "left-arm-up": "second"},
    },
    {
        "check": "seed-goal",
        "claim": "goal",
        "task": "left-arm-out",
        "seeds": [9, 1, 2],
        "needed": 2,
        "at_least": 0.9,
    },
]


def test_video_claims_and_a_goal_on_named_seeds(tmp_path):
    sweep = _video_sweep(tmp_path)
    rows = {r["paper's claim"]: r for r in claim_rows(sweep, VIDEO_CLAIMS)}
    assert list(rows) == [
        "beats OT",
        "RoboCLIP lowest",
        "OT lowest",
        "left-arm-out: SDTW+ above",
        "left-arm-up: SDTW+ above",
        "goal",
    ]
    assert (
        rows["beats OT"]["this sweep"] == "IQM SDTW+ 0.85, OT 0.80; P(SDTW+ > OT) 0.55 [0.30, 0.80]"
    )
    assert rows["beats OT"]["verdict"] == "not reproduced: not separated"
    assert rows["RoboCLIP lowest"]["this sweep"] == (
        "IQM SDTW+ 0.85, ROBOCLIP 0.35; P(SDTW+ > ROBOCLIP) 0.95 [0.90, 1.00]; lowest IQM: ROBOCLIP"
    )
    assert rows["RoboCLIP lowest"]["verdict"] == "reproduces"
    assert rows["OT lowest"]["verdict"] == "not reproduced: ROBOCLIP lowest"
    out = rows["left-arm-out: SDTW+ above"]
    assert out["paper"] == "best" and out["this sweep"] == "OT 0.95, SDTW+ 0.90, ROBOCLIP 0.40"
    assert out["verdict"] == "not reproduced: OT at or above SDTW+"
    assert rows["left-arm-up: SDTW+ above"]["verdict"] == "same (by the mean)"
    assert rows["goal"]["this sweep"] == "last-3 per seed: 0.95, 0.85, 0.92"
    assert rows["goal"]["verdict"] == "met (2/3 seeds)" and rows["goal"]["paper"] == "-"
    # later seeds: the goal stays on the named three, the others are counted beside it
    with (sweep / "summary.csv").open("a") as f:
        f.write("left-arm-out,sdtw+,3,0.50\nleft-arm-out,sdtw+,4,0.99\nleft-arm-up,sdtw+,5,1.0\n")
    goal = claim_rows(sweep, VIDEO_CLAIMS[-1:])[0]
    assert goal["verdict"] == "met (2/3 seeds)"
    # 0.95, 0.85, 0.92, 0.50, 0.99: three at 0.9 or above, mean 4.21 / 5
    assert goal["this sweep"].endswith("; all 5 seeds: 3 >= 0.9 (mean 0.84)")


@pytest.mark.parametrize(
    ("runs", "verdict"),
    [
        ("left-arm-out,sdtw+,9,0.5\n", "open (0/1 seeds)"),  # two missing seeds could meet it
        ("left-arm-out,sdtw+,9,0.5\nleft-arm-out,sdtw+,1,0.5\n", "not met (0/2 seeds)"),
    ],
)
def test_a_seed_goal_stays_open_while_missing_seeds_could_meet_it(tmp_path, runs, verdict):
    sweep = _video_sweep(tmp_path)
    (sweep / "summary.csv").write_text("task,reward,seed,last3_success\n" + runs)
    assert claim_rows(sweep, VIDEO_CLAIMS[-1:])[0]["verdict"] == verdict


def test_sweep_cells_sit_beside_another_sweep_grouped_by_task(tmp_path):
    visual = tmp_path / "visual"
    _write(
        visual / "per_task.csv",
        PER_TASK
        + "crossq,final_success,left-arm-out,sdtw+,2,9 1,0.9,0.8,1.0,0.5,201600\n"
        + "crossq,last3_success,left-arm-out,sdtw+,2,9 1,0.85,0.8,0.9,0.5,201600\n"
        + "crossq,final_success,left-arm-out,roboclip,1,9,0.4,,,0.5,201600\n"
        + "crossq,final_success,left-arm-up,sdtw+,1,9,0.5,,,,201600\n",
    )
    _write(
        visual / "summary.csv",
        "task,reward,seed,last3_success,path\n"
        "left-arm-out,sdtw+,9,0.95,runs/s9\nleft-arm-out,sdtw+,1,0.75,runs/s1\n"
        "left-arm-out,roboclip,9,0.4,\nleft-arm-up,sdtw+,9,,\n",
    )
    for seed, at_100k in ((9, 0.6), (1, 0.9)):  # the first evaluation at or past 100k counts
        _write(
            visual / "runs" / f"s{seed}" / "metrics.csv",
            f"step,success\n80640,0.1\n100800,{at_100k}\n120000,0.2\n",
        )
    state = tmp_path / "state"
    _write(
        state / "per_task.csv",
        PER_TASK
        + "crossq,final_success,left-arm-out,sdtw+,3,9 1 2,1.0,1.0,1.0,0.5,100800\n"
        + "crossq,final_success,left-arm-out,ot,3,9 1 2,0.9,0.8,1.0,0.5,100800\n"
        + "crossq,final_success,right-arm-up,sdtw+,3,9 1 2,0.5,0.4,0.6,0.4,100800\n"
        + "crossq,final_success,left-arm-up,sdtw+,3,9 1 2,0.7,0.6,0.8,0.4,100800\n",
    )
    _write(state / "summary.csv", "task,reward,seed,last3_success\nleft-arm-out,sdtw+,9,1.0\n")
    sweeps = [
        {"sweep": visual, "label": "visual", "names": {"roboclip": "roboclip"}},
        {"sweep": tmp_path / "not-reported", "label": "later"},
        {"sweep": state, "label": "state", "methods": ["sdtw+"]},
    ]
    rows = sweep_cell_rows(sweeps, budget=100_000)
    # only the first sweep's tasks, only SDTW+ from the state sweep, grouped by task
    assert [(r["task"], r["reward"]) for r in rows] == [
        ("left-arm-out", "sdtw+ (visual)"),
        ("left-arm-out", "roboclip"),
        ("left-arm-out", "sdtw+ (state)"),
        ("left-arm-up", "sdtw+ (visual)"),
        ("left-arm-up", "sdtw+ (state)"),
    ]
    assert rows[0] == {
        "task": "left-arm-out",
        "reward": "sdtw+ (visual)",
        "seeds": "2",
        "success at 100k": "0.75",  # (0.6 + 0.9) / 2
        "final success": "0.90 [0.80, 1.00]",
        "last-3 success": "0.85 [0.80, 0.90]",
        "seeds with last-3 >= 0.9": "1/2",
        "standing success (final)": "-",
        "floor": "0.5",
        "steps": "202k",
    }
    assert rows[1]["success at 100k"] == "-" and rows[1]["final success"] == "0.40"
    assert rows[1]["last-3 success"] == "-" and rows[1]["seeds with last-3 >= 0.9"] == "0/1"
    assert rows[2]["seeds"] == "3" and rows[2]["seeds with last-3 >= 0.9"] == "1/1"
    assert rows[3]["floor"] == "-" and rows[3]["seeds with last-3 >= 0.9"] == "0/0"
    assert rows[4]["final success"] == "0.70 [0.60, 0.80]" and rows[4]["steps"] == "101k"
    other = sweep_cell_rows(sweeps[:1], budget=80_000, goal=0.75)
    assert other[0]["success at 80k"] == "0.10" and other[0]["seeds with last-3 >= 0.75"] == "2/2"
    assert sweep_cell_rows(sweeps[1:], budget=100_000) == []  # the first sweep is not reported


def test_inspect_returns_sum_the_per_step_rewards_of_each_policy(tmp_path):
    inspect, sweep = tmp_path / "inspect", tmp_path / "sweep"
    summary = ["task,reward,seed,path"]
    for method, seed, success, rewards in (
        ("sdtw+", 1, 0.5, (1.0, 2.0)),
        ("sdtw+", 9, 1.0, (2.0, 3.5)),
        ("ot", 4, 0.75, (0.25, 0.5)),
    ):
        run = f"runs/t/{method}/algo-seed{seed}"
        summary.append(f"t,{method},{seed},{run}")
        _write(
            sweep / run / "summary.json",
            json.dumps({"final_success": success, "last3_success": success / 2}),
        )
        for kind, scale in (("visual", 1), ("state", 10)):
            lines = [f"{k},{scale * r},9" for k, r in enumerate(rewards)]
            _write(
                inspect / f"x_t_{method}_seed{seed}_{kind}.csv",
                "step,sdtw+,ot\n" + "\n".join(lines) + "\n",
            )
    _write(sweep / "summary.csv", "\n".join(summary) + "\n")
    _write(inspect / "x_t_sdtw+_seed7_visual.csv", "step,sdtw+\n0,1\n")  # no run, no state file
    rows = inspect_return_rows(sweep, inspect, "t", prefix="x_")
    assert rows == [  # best final success first
        {
            "seed": "9",
            "final success": "1.00",
            "last-3 success": "0.50",
            "SDTW+ return, visual": "6",  # 2.0 + 3.5 = 5.5, printed without decimals: half to even
            "SDTW+ return, state": "55",
        },
        {
            "seed": "1",
            "final success": "0.50",
            "last-3 success": "0.25",
            "SDTW+ return, visual": "3",
            "SDTW+ return, state": "30",
        },
    ]
    both = inspect_return_rows(sweep, inspect, "t", ("sdtw+", "ot"), prefix="x_", reward="ot")
    assert [(r["trained with"], r["seed"]) for r in both] == [
        ("sdtw+", "9"),
        ("ot", "4"),
        ("sdtw+", "1"),
    ]
    assert both[1]["OT return, visual"] == "18" and both[1]["OT return, state"] == "18"
    assert inspect_return_rows(sweep, inspect, "t", prefix="other_") == []


# --------------------------------------------------------------------------------------------
# Run records, encoder evaluations, reward fidelity
# --------------------------------------------------------------------------------------------


def test_run_records_are_parsed_from_their_names(tmp_path):
    _write(
        tmp_path / "left-arm-out_sdtw+-visual_crossq256-seed9.summary.json",
        json.dumps(
            {
                "steps": 100_800,
                "final_success": 0.86,
                "best_success": 1.0,
                "still_standing_floor": 0.5,
                "final_torso_height": 1.234,
                "steps_per_second": 345.6,
            }
        ),
    )
    _write(
        tmp_path / "t_ot_sac-seed1.summary.json",
        json.dumps(
            {
                "steps": 2_000,
                "final_success": 0.0,
                "best_success": 0.25,
                "final_torso_height": 0.9,
                "steps_per_second": 10,
            }
        ),
    )
    assert run_record_rows(tmp_path) == [
        {
            "task": "left-arm-out",
            "reward": "sdtw+-visual",
            "algo": "CrossQ (critic 256)",
            "steps": "101k",
            "final success": "0.86",
            "best success": "1.00",
            "floor": "0.5",
            "final torso height": "1.23",
            "env steps/s": "346",
        },
        {
            "task": "t",
            "reward": "ot",
            "algo": "SAC",
            "steps": "2k",
            "final success": "0.00",
            "best success": "0.25",
            "floor": "-",
            "final torso height": "0.90",
            "env steps/s": "10",
        },
    ]


def test_record_curves_take_the_evaluation_after_each_step(tmp_path):
    metrics = "step,success\n20160,0.25\n40320,0.5\n45000,0.0\n60480,1.0\n"
    for name in ("a", "b"):
        _write(tmp_path / f"{name}.metrics.csv", metrics)
        _write(
            tmp_path / f"{name}.summary.json",
            json.dumps({"steps_per_second": 123.4, "reward_share": 0.0625}),
        )
    rows = record_curve_rows(tmp_path, {"b": "second", "a": "first"}, "distance", until=80_000)
    assert rows[0] == {
        "distance": "second",
        "20k": "0.25",
        "40k": "0.50",  # 40320, not the late 45000
        "60k": "1.00",
        "80k": "-",
        "env steps/s": "123",
        "reward share": "6.25%",
    }
    assert [r["distance"] for r in rows] == ["second", "first"]
    assert record_curve_rows(tmp_path, {"a": "x", "missing": "y"}) == []


def test_encoder_rows_read_the_evaluations(tmp_path):
    _write(
        tmp_path / "e1.json",
        json.dumps(
            {
                "test_frames": 100,
                "fallen_frames": 10,
                "mean_geom_error_cm": 2.5,
                "mean_geom_error_cm_ci": [2.25, 2.75],
                "mean_arm_error_cm": 3.0,
                "ood_auroc": 0.9123,
                "frames_per_second": 12345.6,
                "threads": 1,
                "bf16": True,
            }
        ),
    )
    _write(
        tmp_path / "e2.json",
        json.dumps(
            {
                "test_frames": 50,
                "fallen_frames": 0,
                "test_rollouts": 5,
                "mean_geom_error_cm": 1.0,
                "mean_arm_error_cm": 1.5,
                "mean_arm_depth_error_cm": 1.25,
                "mean_arm_image_plane_error_cm": 0.5,
                "ood_auroc": 0.5,
                "frames_per_second": 999.4,
                "threads": 2,
            }
        ),
    )
    _write(tmp_path / "m1.csv", "epoch,seconds\n1,600\n2,1234.4\n")
    labels = {"trained on": "seed 0", "evaluated on": "test split"}
    encoders = [
        {
            "encoder": "one",
            **labels,
            "eval": "e1.json",
            "metrics": "m1.csv",
            "training": "1 thread",
        },
        {"encoder": "missing", **labels, "eval": "none.json"},
        {"encoder": "two", **labels, "eval": "e2.json"},
    ]
    assert encoder_rows(tmp_path, encoders) == [
        {
            "encoder": "one",
            "trained on": "seed 0",
            "evaluated on": "test split",
            "test / fallen frames": "100 / 10",
            "all geoms (cm)": "2.50 [2.25, 2.75]",
            "arm geoms (cm)": "3.00",
            "arms: depth / image plane (cm)": "-",
            "OOD AUROC": "0.912",
            "train time": "1,234 s (1 thread)",
            "encode frames/s": "12,346 (bf16, 1 thread)",
        },
        {
            "encoder": "two",
            "trained on": "seed 0",
            "evaluated on": "test split",
            "test / fallen frames": "50 / 0 (5 test rollouts)",
            "all geoms (cm)": "1.00",
            "arm geoms (cm)": "1.50",
            "arms: depth / image plane (cm)": "1.25 / 0.50",
            "OOD AUROC": "0.500",
            "train time": "-",
            "encode frames/s": "999 (fp32, 2 threads)",
        },
    ]


def test_fidelity_rows_and_json_columns(tmp_path):
    keys = {
        f"spearman_{m}_{mode}_{subset}_mean": value
        for m, mode, base in (("sdtw+", "none", 0.5), ("sdtw", "distance", 0.1))
        for subset, value in (("standing", base), ("fell", base / 2), ("all", base + 0.0004))
    }
    _write(tmp_path / "f1.json", json.dumps(keys))
    _write(tmp_path / "f1.csv", "rollout,fell\n0,True\n1,False\n2,False\n")
    runs = {
        "f1.json": {"encoder": "v1", "rollouts_csv": "f1.csv", "rollouts": "current"},
        "none.json": {"encoder": "v0", "rollouts_csv": "none.csv", "rollouts": "old"},
    }
    rewards = [
        {"reward": "SDTW+", "uncertainty": "none", "method": "sdtw+", "mode": "none"},
        {"reward": "SDTW", "uncertainty": "eq. 5", "method": "sdtw", "mode": "distance"},
    ]
    assert fidelity_rows(tmp_path, runs, rewards) == [
        {
            "reward": "SDTW+",
            "uncertainty": "none",
            "encoder": "v1",
            "rollouts": "current (2 standing, 1 fall)",
            "standing": "0.500",
            "fell": "0.250",
            "all": "0.500",
        },
        {
            "reward": "SDTW",
            "uncertainty": "eq. 5",
            "encoder": "v1",
            "rollouts": "current (2 standing, 1 fall)",
            "standing": "0.100",
            "fell": "0.050",
            "all": "0.100",
        },
    ]
    _write(tmp_path / "f2.json", json.dumps({"a": 0.25, "b": 1}))
    _write(tmp_path / "f3.json", json.dumps({"a": 0.5, "b": 0.125}))
    columns = {"A": "a", "B": "b"}
    assert json_column_rows(tmp_path, {"f3.json": "three", "f2.json": "two"}, columns, "x", 2) == [
        {"x": "three", "A": "0.50", "B": "0.12"},
        {"x": "two", "A": "0.25", "B": "1.00"},
    ]
    assert json_column_rows(tmp_path, {"f2.json": "two", "no.json": "-"}, columns, min_rows=2) == []


# --------------------------------------------------------------------------------------------
# The table file and the script
# --------------------------------------------------------------------------------------------


def _table_tree(root: Path) -> Path:
    """A repository in miniature: a table file with one derived CSV, a page showing it."""
    spec = {
        "pages": ["README.md", "pages/*.md"],
        "tables": {
            "tables/runs.csv": {"rows": "run-records", "records": "records"},
            "tables/later.csv": {"rows": "run-records", "records": "no-records-yet"},
        },
    }
    _write(root / "tables.yaml", yaml.safe_dump(spec))
    _write(root / "README.md", "# x\n")
    _write(
        root / "pages" / "runs.md",
        "runs:\n<!-- results-table: tables/runs.csv columns=task,steps -->\n"
        "<!-- /results-table -->\n",
    )
    return root / "tables.yaml"


def _record(root: Path, final: float) -> None:
    summary = {
        "steps": 1000,
        "final_success": final,
        "best_success": 1.0,
        "final_torso_height": 1.0,
        "steps_per_second": 1.0,
    }
    _write(root / "records" / "t_ot_sac-seed1.summary.json", json.dumps(summary))


def test_a_table_file_entry_derives_its_csv_and_a_stale_one_is_found(tmp_path):
    tables = load_tables(_table_tree(tmp_path))["tables"]
    assert write_derived(tables, tmp_path) == [] and stale_derived(tables, tmp_path) == []
    assert not (tmp_path / "tables").exists()  # no records: no CSV
    _record(tmp_path, 0.5)
    assert stale_derived(tables, tmp_path) == ["tables/runs.csv"]  # records but no CSV
    assert write_derived(tables, tmp_path) == ["tables/runs.csv"]
    text = (tmp_path / "tables/runs.csv").read_bytes().decode()
    assert text == csv_text(derive(tables["tables/runs.csv"], tmp_path))
    assert text.splitlines()[1].startswith("t,ot,SAC,1k,0.50,1.00,-,")
    assert stale_derived(tables, tmp_path) == [] and write_derived(tables, tmp_path) == []
    _record(tmp_path, 0.75)
    assert stale_derived(tables, tmp_path) == ["tables/runs.csv"]


def test_the_table_file_names_known_builders_and_paths_resolve_inside_lists(tmp_path):
    _write(tmp_path / "bad.yaml", "tables:\n  x.csv: {rows: nope}\n")
    with pytest.raises(ValueError, match=r"x\.csv names rows 'nope'; known builders"):
        load_tables(tmp_path / "bad.yaml")
    _write(tmp_path / "empty.yaml", "")
    assert load_tables(tmp_path / "empty.yaml") == {"pages": [], "tables": {}}
    # sweep-cells: the `sweep` of each listed sweep is a path under the root
    _write(tmp_path / "s" / "per_task.csv", PER_TASK + "c,final_success,t,m,1,9,0.5,,,,1000\n")
    entry = {"rows": "sweep-cells", "budget": 1000, "sweeps": [{"sweep": "s", "label": "L"}]}
    assert [r["reward"] for r in derive(entry, tmp_path)] == ["m (L)"]


def test_the_script_writes_and_checks_csvs_and_tables(tmp_path, capsys):
    script = _render_script()
    tables = _table_tree(tmp_path)
    argv = ["--root", str(tmp_path), "--tables", str(tables)]
    _record(tmp_path, 0.5)
    assert script.main([*argv, "--check"]) == 1  # the CSV is missing
    assert "tables/runs.csv is stale" in capsys.readouterr().out
    assert script.main(argv) == 0
    assert (tmp_path / "pages/runs.md").read_text() == (
        "runs:\n<!-- results-table: tables/runs.csv columns=task,steps -->\n"
        "| task | steps |\n|---|---|\n| t | 1k |\n<!-- /results-table -->\n"
    )
    capsys.readouterr()
    assert script.main([*argv, "--check"]) == 0
    _record(tmp_path, 0.75)  # a stale derived CSV
    assert script.main([*argv, "--check"]) == 1
    assert "tables/runs.csv is stale against its records" in capsys.readouterr().out
    assert script.main(argv) == 0
    (tmp_path / "tables/runs.csv").write_text("task,steps\nt,2k\n")  # a stale table
    assert script.main([*argv, "--check", "pages/runs.md"]) == 1
    assert "pages/runs.md: the table from tables/runs.csv is stale" in capsys.readouterr().out


def test_a_quick_check_leaves_out_only_the_csvs_that_bootstrap(tmp_path, capsys):
    """--check --quick recomputes every derived CSV but those of builders that draw their own
    bootstrap (budget-by-method), and still compares every page's tables with their CSVs."""
    script = _render_script()
    tables = _table_tree(tmp_path)
    spec = yaml.safe_load(tables.read_text())
    spec["tables"]["tables/budget.csv"] = {
        "rows": "budget-by-method",
        "sweeps": [{"sweep": "sweep", "label": "1k"}],
        "tasks": ["t"],
        "scores": {"final_success": "success"},
        "reps": 20,
    }
    tables.write_text(yaml.safe_dump(spec))
    page = "<!-- results-table: tables/budget.csv columns=method -->\n<!-- /results-table -->\n"
    _write(tmp_path / "pages" / "budget.md", page)
    argv = ["--root", str(tmp_path), "--tables", str(tables)]
    _record(tmp_path, 0.5)
    _summary_sweep(tmp_path / "sweep", {("ot", "t"): [(0.5, 0.0), (1.0, 0.0)]})
    assert script.main(argv) == 0 and (tmp_path / "tables/budget.csv").is_file()
    assert script.main([*argv, "--check", "--quick"]) == 0
    capsys.readouterr()
    _record(tmp_path, 0.75)  # both CSVs stale against their records
    _summary_sweep(tmp_path / "sweep", {("ot", "t"): [(0.0, 0.0), (0.25, 0.0)]})
    assert script.main([*argv, "--check", "--quick"]) == 1
    assert capsys.readouterr().out.splitlines() == [
        "tables/runs.csv is stale against its records; run scripts/render-results.py"
    ]
    assert script.main([*argv, "--check"]) == 1
    assert "tables/budget.csv is stale against its records" in capsys.readouterr().out
    assert script.main(argv) == 0
    (tmp_path / "tables/budget.csv").write_text("method\nsdtw+\n")  # a table stale by hand
    assert script.main([*argv, "--check", "--quick"]) == 1
    assert "pages/budget.md: the table from tables/budget.csv is stale" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        script.main([*argv, "--quick"])  # --quick only checks


def test_the_installed_package_names_no_table_builder_and_no_path_of_this_repository():
    """What renders this repository's pages lives in scripts/, not in the package a user
    installs: no source or data file of src/seqreward names the builders or a path under the
    repository's results/ or docs/ (docstrings included; the policy_grid example that named
    results/metaworld-cpu and docs/metaworld/rollouts.gif fails here)."""
    package = ROOT / "src" / "seqreward"
    pattern = re.compile(r"table_rows|table_claims|results_tables|(?<![\w.-])(results|docs)/")
    found = [
        f"{path.relative_to(ROOT)}:{number}: {line.strip()}"
        for path in sorted(package.rglob("*"))
        if path.suffix in {".py", ".yaml", ".yml", ".md", ".txt", ".json"}
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert found == []


def test_the_repository_tables_are_rendered_from_their_csvs(capsys):
    """docs/tables.yaml's derived CSVs and every marked table of its pages unchanged, in about a
    second (the script's --check --quick: each CSV whose builder reads a report recomputed from
    its records, each page's tables against their CSVs); the bootstrapped ones in the slow test
    below."""
    status = _render_script().main(["--check", "--quick"])
    assert status == 0, capsys.readouterr().out  # names what is stale and the command to fix it


@pytest.mark.slow
def test_the_repository_tables_are_what_their_records_give(capsys):
    """docs/tables.yaml renders the committed CSVs and every marked table unchanged (the
    script's --check: each derived CSV recomputed from its records, each page's tables),
    the budget-by-method CSVs' bootstraps included (about 15 s)."""
    status = _render_script().main(["--check"])
    assert status == 0, capsys.readouterr().out  # names what is stale and the command to fix it


def _summary_sweep(path: Path, scores: dict[tuple[str, str], list[tuple[float, float]]]) -> Path:
    """A reported sweep as budget_rows reads it: summary.csv rows of (reward, task) -> per seed
    (final_success, final_standing_success); per_task.csv only marks it reported."""
    rows = [
        {
            "task": task,
            "reward": reward,
            "seed": seed,
            "final_success": a,
            "final_standing_success": b,
        }
        for (reward, task), values in scores.items()
        for seed, (a, b) in enumerate(values)
    ]
    write_csv(path / "summary.csv", rows, list(rows[0]))
    _write(path / "per_task.csv", "score,task,method\n")
    return path


def _assert_bootstrap_interval(cell: str, statistic, matrices) -> None:
    """A budget_rows cell ``"<point> [<low>, <high>]"``: its 95% CI is a stratified bootstrap of
    ``statistic`` over ``matrices`` ((seeds, tasks) each, seeds redrawn within each task, each
    matrix independently): both bounds within the report test's window of an independent
    bootstrap, widened by the cell's rounding to two decimals."""
    from test_report import assert_within_window, stratified_quantiles

    match = re.fullmatch(r"-?\d+\.\d\d \[(-?\d+\.\d\d), (-?\d+\.\d\d)\]", cell)
    assert match, cell
    window = stratified_quantiles(statistic, matrices)
    assert_within_window(float(match[1]), float(match[2]), window, slack=0.005 + 1e-9)


def test_budget_rows_pool_sweeps_per_budget_and_match_hand_iqm_and_improvement(tmp_path):
    """Points by hand; intervals against an independent stratified bootstrap. Two mutations of
    budget_rows that keep every point and fail here: the IQM bootstrapped without the strata
    (a method's (seeds, tasks) matrix passed as ``x.reshape(-1, 1)``: runs redrawn across
    tasks), and P(sdtw+ > method) printed with the IQM's interval."""
    import numpy as np
    import scipy.stats

    from test_report import stacked_iqm, stacked_probability_of_improvement

    sdtw = {"t1": [(1.0, 0.0), (0.6, 0.2), (0.8, 0.0)], "t2": [(0.4, 0.0), (0.9, 0.4), (0.5, 0.0)]}
    ot = {"t1": [(0.7, 0.0), (0.6, 0.0), (0.2, 0.1)], "t2": [(0.3, 0.0), (0.9, 0.0), (0.1, 0.0)]}
    none = {"t1": [(0.4, 0.0)] * 3, "t2": [(0.4, 0.0)] * 3}
    small = _summary_sweep(
        tmp_path / "100k",
        {
            **{("sdtw+", t): v for t, v in sdtw.items()},
            **{("ot", t): v for t, v in ot.items()},
            ("sdtw+", "other-task"): [(0.0, 0.0)],
        },
    )
    control = _summary_sweep(tmp_path / "control", {("none", t): v for t, v in none.items()})
    large = _summary_sweep(
        tmp_path / "500k",
        {
            **{("sdtw+", t): [(1.0, 0.5), (0.5, 0.5)] for t in ("t1", "t2")},
            **{("ot", t): [(0.8, 0.0)] for t in ("t1", "t2")},
        },
    )
    rows = budget_rows(
        [
            {"sweep": [small, control], "label": "100k"},
            {"sweep": large, "label": "500k"},
            {"sweep": tmp_path / "not-reported", "label": "1M"},
        ],
        tasks=["t1", "t2"],
        scores={"final_success": "success", "final_standing_success": "standing"},
        methods=["none", "sdtw+", "ot"],
        reps=1000,
    )
    assert [(r["steps"], r["method"], r["seeds per task"]) for r in rows] == [
        ("100k", "none", "3"),
        ("100k", "sdtw+", "3"),
        ("100k", "ot", "3"),
        ("500k", "sdtw+", "2"),
        ("500k", "ot", "1"),
    ]

    def matrix(cells, k):  # (seeds, tasks) of score k
        return np.array([[v[k] for v in cells[t]] for t in ("t1", "t2")]).T

    for row, cells in zip(rows[:3], (none, sdtw, ot), strict=True):
        for k, column in enumerate(("success", "standing")):
            iqm = scipy.stats.trim_mean(matrix(cells, k).ravel(), 0.25)
            assert row[column].startswith(f"{iqm:.2f} ["), (row, iqm)
            _assert_bootstrap_interval(row[column], stacked_iqm, [matrix(cells, k)])
    diff = matrix(sdtw, 0)[:, None, :] - matrix(ot, 0)[None, :, :]
    poi = ((diff > 0) + 0.5 * (diff == 0)).mean()
    assert rows[2]["P(sdtw+ > method)"].startswith(f"{poi:.2f} [")
    pair = [matrix(sdtw, 0), matrix(ot, 0)]
    _assert_bootstrap_interval(
        rows[2]["P(sdtw+ > method)"], stacked_probability_of_improvement, pair
    )
    assert rows[1]["P(sdtw+ > method)"] == "-"
    assert rows[3]["standing"] == "0.50 [0.50, 0.50]"
    assert rows[4]["success"] == "0.80 (1 seed)" and rows[4]["standing"] == "0.00 (1 seed)"
    # SDTW+'s two seeds against OT's one: beats it on one seed of each task, no interval
    assert rows[4]["P(sdtw+ > method)"] == "0.50 (1 seed)"
    # the first column can name what differs between the sweeps, e.g. the demo
    (named,) = budget_rows(
        [{"sweep": large, "label": "aligned"}],
        tasks=["t1"],
        scores={"final_success": "success"},
        methods=["sdtw+"],
        reps=50,
        label_column="demo",
    )
    assert list(named)[:2] == ["demo", "method"] and named["demo"] == "aligned"
    # an entry's own tasks: the same sweep on t1 alone, then on both (OT's one seed per task
    # everywhere); SDTW+ on t1 alone has IQM 0.8 (1.0, 0.6, 0.8), on both 0.7 by hand above
    one, both = budget_rows(
        [
            {"sweep": small, "label": "t1", "tasks": ["t1"]},
            {"sweep": small, "label": "t1 and t2"},
        ],
        tasks=["t1", "t2"],
        scores={"final_success": "success"},
        methods=["sdtw+"],
        reps=50,
        label_column="tasks",
    )
    assert (one["tasks"], both["tasks"]) == ("t1", "t1 and t2")
    assert one["success"].startswith("0.80 [")
    both_iqm = scipy.stats.trim_mean(matrix(sdtw, 0).ravel(), 0.25)
    assert both["success"].startswith(f"{both_iqm:.2f} [")


def test_budget_rows_by_setting_give_a_grids_values_rows_of_their_own(tmp_path):
    """A comparison (setting ``crossq``) pooled with a sweep of one reward over a grid: with
    ``by_setting`` each grid value is its own method, scored on its own runs only, two seeds per
    task: points by hand, intervals against an independent stratified bootstrap of those runs
    (both mutations of the test above fail here too)."""
    import numpy as np
    import scipy.stats

    from test_report import stacked_iqm, stacked_probability_of_improvement

    def sweep(path: Path, runs: list[tuple[str, str, str, float]]) -> Path:
        rows = [
            {"setting": setting, "algo": "crossq", "task": task, "reward": reward, "seed": seed,
             "final_success_steps": score}
            for seed, (setting, reward, task, score) in enumerate(runs)
        ]  # fmt: skip
        write_csv(path / "summary.csv", rows, list(rows[0]))
        _write(path / "per_task.csv", "score,task,method\n")
        return path

    comparison = sweep(
        tmp_path / "aligned",
        [
            ("crossq", m, t, v)
            for m, v in (("sdtw+", 30.0), ("orca", 0.0))
            for t in ("a", "b")
            for _ in range(2)
        ],
    )
    tuned_runs = {"a": [5.0, 15.0], "b": [40.0, 20.0]}  # per task, by seed
    tau = sweep(
        tmp_path / "tau",
        [("crossq (tau_reward=1.0)", "orca", t, v) for t in ("a", "b") for v in tuned_runs[t]],
    )
    entry = {"sweep": [comparison, tau], "label": "aligned"}
    kwargs = {"tasks": ["a", "b"], "scores": {"final_success_steps": "steps"}, "reps": 1000}
    rows = budget_rows([entry], by_setting=True, **kwargs)
    assert [(r["method"], r["seeds per task"]) for r in rows] == [
        ("sdtw+", "2"),
        ("orca", "2"),
        ("orca (tau_reward=1.0)", "2"),
    ]
    (tuned,) = [r for r in rows if r["method"] == "orca (tau_reward=1.0)"]
    matrix = np.array([tuned_runs["a"], tuned_runs["b"]]).T  # (seeds, tasks)
    # IQM of 5, 15, 20, 40: the mean of the middle two
    assert tuned["steps"].startswith(
        f"{scipy.stats.trim_mean([5.0, 15.0, 20.0, 40.0], 0.25):.2f} ["
    )
    _assert_bootstrap_interval(tuned["steps"], stacked_iqm, [matrix])
    # SDTW+'s 30 beats 5 and 15 on a, 20 but not 40 on b (orca's own 0s do not count here):
    # P = (1 + 1/2) / 2; redrawing the grid's runs gives 1/2, 3/4 or 1
    sdtw = np.full((2, 2), 30.0)
    _assert_bootstrap_interval(
        tuned["P(sdtw+ > method)"], stacked_probability_of_improvement, [sdtw, matrix]
    )
    assert tuned["P(sdtw+ > method)"] == "0.75 [0.50, 1.00]"
    (plain,) = [r for r in rows if r["method"] == "orca"]
    assert (
        plain["steps"] == "0.00 [0.00, 0.00]" and plain["P(sdtw+ > method)"] == "1.00 [1.00, 1.00]"
    )
    # without it the grid's runs join the reward's own: one orca row of both
    assert [r["method"] for r in budget_rows([entry], **kwargs)] == ["sdtw+", "orca"]


def test_tuning_rows_pick_each_methods_best_value_of_its_own_grid(tmp_path):
    """Two seeds per value; orca ties on the score and is decided by the tie score, ot ties on
    both (the first value wins); TemporalOT's runs sit in a nested sweep tuning its own option."""
    scores = {  # (reward, value) -> per seed (final, last-3)
        ("sdtw+", 0.03): [(0.0, 1.0), (2.0, 1.0)],
        ("sdtw+", 0.1): [(6.0, 2.0), (4.0, 4.0)],
        ("sdtw+", 0.3): [(3.0, 9.0), (3.0, 9.0)],
        ("orca", 0.03): [(5.0, 1.0), (5.0, 1.0)],
        ("orca", 0.1): [(5.0, 3.0), (5.0, 3.0)],
        ("ot", 0.1): [(1.0, 1.0), (1.0, 1.0)],
        ("ot", 0.3): [(1.0, 1.0), (1.0, 1.0)],
    }
    nested = {("temporal-ot", 0.01): [(2.0, 0.0)], ("temporal-ot", 0.003): [(7.0, 0.0)]}
    rows = []
    for (reward, value), found in {**scores, **nested}.items():
        for seed, (final, last3) in enumerate(found):
            if reward == "temporal-ot":
                name, config = f"tot/runs/{seed}-{value}", {"reward_options": {"eps": value}}
            else:
                name, config = f"runs/{reward}/{seed}-{value}", {"tau_reward": value}
            config |= {"reward": reward, "seed": seed}
            _write(tmp_path / name / "config.json", json.dumps({"config": config}))
            rows.append({"reward": reward, "seed": seed, "path": name, "f": final, "l3": last3})
    sweep = {"rewards": ["sdtw+", "orca", "temporal-ot", "ot"]}
    _write(tmp_path / "sweep.json", json.dumps({**sweep, "grid": {"tau_reward": [0.03, 0.1, 0.3]}}))
    eps = {"reward_options": [{"eps": 0.003}, {"eps": 0.01}]}
    _write(tmp_path / "tot" / "sweep.json", json.dumps({"rewards": ["temporal-ot"], "grid": eps}))
    rows.sort(key=lambda r: str(r["l3"]))  # summary.csv's order is not the grid's
    write_csv(tmp_path / "summary.csv", rows, list(rows[0]))
    _write(tmp_path / "per_task.csv", "score,task,method\n")
    table = tuning_rows(tmp_path, score="f", tie="l3")
    got = [
        (r["method"], r["tuned"], r["value"], r["f"], r["l3"], r["runs"], r["chosen"], r["why"])
        for r in table
    ]
    assert got == [
        ("sdtw+", "tau_reward", "0.03", "1.00", "1.00", "2", "", ""),
        ("sdtw+", "tau_reward", "0.1", "5.00", "3.00", "2", "yes", "best"),
        ("sdtw+", "tau_reward", "0.3", "3.00", "9.00", "2", "", ""),
        ("orca", "tau_reward", "0.03", "5.00", "1.00", "2", "", ""),
        ("orca", "tau_reward", "0.1", "5.00", "3.00", "2", "yes", "best"),
        ("temporal-ot", "reward_options", "eps=0.003", "7.00", "0.00", "1", "yes", "best"),
        ("temporal-ot", "reward_options", "eps=0.01", "2.00", "0.00", "1", "", ""),
        ("ot", "tau_reward", "0.1", "1.00", "1.00", "2", "yes", "tie: first listed"),
        ("ot", "tau_reward", "0.3", "1.00", "1.00", "2", "", ""),
    ]
    assert tuning_rows(tmp_path / "not-reported", score="f", tie="l3") == []
    # a full tie goes to the preferred (untuned) value where there is one
    prefer = {"tau_reward": 0.3, "reward_options": "eps=0.01"}
    chosen = {
        r["method"]: r["value"] for r in tuning_rows(tmp_path, "f", "l3", prefer) if r["chosen"]
    }
    assert chosen == {"sdtw+": "0.1", "orca": "0.1", "temporal-ot": "eps=0.003", "ot": "0.3"}
    # a value named for a method decides its tie (other evidence) and no clear winner's choice
    named = {"ot": "0.1", "sdtw+": "0.3"}
    rows = tuning_rows(tmp_path, "f", "l3", prefer, prefer_method=named)
    chosen = {r["method"]: (r["value"], r["why"]) for r in rows if r["chosen"]}
    assert chosen["ot"] == ("0.1", "tie: named for this method")
    assert chosen["sdtw+"] == ("0.1", "best")


def test_policy_audit_rows_put_each_tasks_expert_rank_side_by_side(tmp_path):
    from seqreward.envs.metaworld.policy_audit import write_audit
    from seqreward.evaluation.audit import PolicyReturnRow

    def row(reward, policy, value, rank):
        return PolicyReturnRow(reward, policy, 2, value, 0.0, 0.0, rank)

    a = [row("orca", "scripted expert", 4.0, 1), row("orca", "never moves", 0.0, 2)]
    a += [row("ot", "never moves", 3.0, 1), row("ot", "scripted expert", 2.0, 2)]
    a += [row("ot", "random actions", 0.0, 3)]
    b = [row("ot", "scripted expert", 5.0, 1), row("ot", "never moves", 1.0, 2)]
    write_audit(a, tmp_path / "audit-t1")
    write_audit(b, tmp_path / "audit-t2")
    rows = policy_audit_rows(tmp_path / "audit-{task}", ["t1", "t2", "t3"])
    # margins: (expert - best other) / (highest - lowest): orca 4/4, ot (2 - 3)/3 and 4/4
    assert rows == [
        {"reward": "orca", "t1": "1 (+1.00)", "t2": "-"},
        {"reward": "ot", "t1": "2 (-0.33)", "t2": "1 (+1.00)"},
    ]
    assert policy_audit_rows(tmp_path / "none-{task}", ["t1"]) == []


def test_policy_return_rows_give_each_policys_rank_and_scaled_return_per_reward(tmp_path):
    from seqreward.envs.metaworld.policy_audit import write_audit
    from seqreward.evaluation.audit import PolicyReturnRow

    def row(reward, policy, value, rank, success=0.0):
        return PolicyReturnRow(reward, policy, 2, value, 0.0, success, rank)

    rows = [row("orca", "scripted expert", 4.0, 1, 30.0), row("orca", "learned: ot seed 1", 1.0, 2)]
    rows += [row("orca", "never moves", 0.0, 3)]
    rows += [row("ot", "never moves", 3.0, 1), row("ot", "scripted expert", 2.0, 2, 30.0)]
    rows += [row("ot", "learned: ot seed 1", -1.0, 3)]
    write_audit(rows, tmp_path / "audit")
    # scaled: (return - lowest) / (highest - lowest) per reward; orca 4/4, 1/4, 0; ot 3/4, 4/4, 0
    assert policy_return_rows(tmp_path / "audit") == [
        {
            "policy": "scripted expert",
            "success steps": "30.0",
            "orca": "1 (1.00)",
            "ot": "2 (0.75)",
        },
        {
            "policy": "learned: ot seed 1",
            "success steps": "0.0",
            "orca": "2 (0.25)",
            "ot": "3 (0.00)",
        },
        {"policy": "never moves", "success steps": "0.0", "orca": "3 (0.00)", "ot": "1 (1.00)"},
    ]
    assert policy_return_rows(tmp_path / "none") == []


def test_miss_kinds_name_each_miss_from_the_learned_policy_audit(tmp_path):
    """Three misses, one of each kind, by hand: under ``ot`` a failing learned policy (DTW's) is
    paid more than the expert (diagnosis wrong, although OT's own policy is paid less); under
    ``orca`` its own policy is paid less and only a policy that does the task beats the expert
    (learner missed); ``temporal-ot`` has no learned policy of its own and nothing failing above
    the expert (not audited). A hit, another sweep's miss and a task without an audit are left
    out. Mutations that fail here: the kind read from the reward's own policy alone (ot: learner
    missed), a successful policy counted as failing (orca: diagnosis wrong)."""
    header = "sweep,env,task,method,temperature,margin,outcome,verdict\n"
    miss = '"miss: predicted learnable, not learned"'
    validation = _write(
        tmp_path / "validation.csv",
        header
        + f"cmp,metaworld,a,ot,tau_reward=0.1,+0.2,0.0,{miss}\n"
        + f"cmp,metaworld,a,orca,tau_reward=0.3,+0.9,0.0,{miss}\n"
        + f"cmp,metaworld,a,temporal-ot,eps=0.01,+0.1,0.0,{miss}\n"
        + "cmp,metaworld,a,dtw,tau_reward=0.1,+0.3,5.0,hit\n"
        + f"other,metaworld,a,ot,tau_reward=0.1,+0.2,0.0,{miss}\n"
        + f"cmp,metaworld,no-audit,ot,tau_reward=0.1,+0.2,0.0,{miss}\n",
    )
    # reward -> policy -> (mean return, success steps)
    returns = {
        "ot": {"scripted expert": (10, 30), "learned: ot seed 1": (4, 0), "learned: dtw seed 1":
               (12, 0), "learned: orca seed 1": (2, 20), "never moves": (0, 0)},
        "orca (tau=0.3)": {"scripted expert": (5, 30), "learned: dtw seed 1": (6, 20),
                           "learned: orca seed 1": (3, 0), "learned: ot seed 1": (1, 0),
                           "never moves": (0, 0)},
        "temporal-ot (eps=0.01)": {"scripted expert": (-1, 30), "learned: ot seed 1": (-3, 0),
                                   "never moves": (-4, 0)},
    }  # fmt: skip
    lines = ["reward,policy,episodes,mean_return,std_return,success,rank"]
    for reward, policies in returns.items():
        for policy, (value, success) in policies.items():
            lines.append(f"{reward},{policy},5,{value},0,{success},0")
    audit = _write(tmp_path / "audit-a" / "audit.csv", "\n".join(lines) + "\n").parent
    rows = miss_kind_rows(validation, [{"task": "a", "audit": audit}], validation_sweep="cmp")
    assert [(r["method"], r["kind"].split(":")[0]) for r in rows] == [
        ("ot", "diagnosis wrong"),
        ("orca", "learner missed"),
        ("temporal-ot", "not audited (no learned policy of this reward's in the audit)"),
    ]
    ot, orca, _ = rows
    # scaled to each reward's range: ot 0..12, expert 10/12, its own 4/12, DTW's 12/12
    assert ot["expert (scaled)"] == "0.83"
    assert ot["own learned policy (scaled, success steps)"] == "ot seed 1: 0.33, 0.0"
    assert ot["best-paid failing learned policy (scaled)"] == "dtw seed 1: 1.00"
    # orca: DTW's policy (20 success steps) is paid most, but it does the task: not failing
    assert orca["own learned policy (scaled, success steps)"] == "orca seed 1: 0.50, 0.0"
    assert orca["best-paid failing learned policy (scaled)"] == "orca seed 1: 0.50"


def test_a_learner_missed_is_replaced_by_what_the_budget_study_measured():
    """docs/metaworld/budget-study.md's rule, case by case by hand: the reward learning with
    more updates is a starved learner (whatever env did, and while another ratio is pending);
    not learning anywhere while env learns is the reward's failure; neither is the task beyond
    the learner; any cell the answer still depends on being pending keeps it open; a reward
    the study never reran fails where env solves the task at 0.125 and otherwise keeps its
    class. Mutations that fail here: "yes" at 1.0 only
    ignored, a pending env read as "no" (beyond instead of pending)."""
    from results_tables.audits import LEARNER_MISSED, measured_kind

    def cells(**learns):  # ratio "r0_5" -> "0.5"
        return {k[1:].replace("_", "."): {"learns": v} for k, v in learns.items()}

    assert measured_kind(cells(r0_5="no", r1_0="yes"), {}).startswith("starved learner")
    assert "at 1.0 updates" in measured_kind(cells(r0_5="no", r1_0="yes"), {})
    assert measured_kind(cells(r0_5="yes", r1_0="pending"), {}).startswith("starved learner")
    assert measured_kind(cells(r0_5="no", r1_0="pending"), cells(r0_125="yes")).startswith(
        "pending: the reward's"
    )
    fails = measured_kind(cells(r0_5="no"), cells(r0_125="no", r0_5="yes"))
    assert fails == "the reward fails: env learns the task (at 0.5), the reward at no ratio"
    assert measured_kind(cells(r0_5="no"), cells(r0_125="no", r0_5="pending")).startswith(
        "pending: the env reward's"
    )
    assert measured_kind(cells(r0_5="no"), cells(r0_125="no", r0_5="no")).startswith(
        "the task is beyond this learner at this budget"
    )
    # not rerun: fails where env solves the task at the miss's own budget, else kept
    assert measured_kind({}, cells(r0_125="yes")).startswith("the reward fails at 0.125")
    kept = measured_kind({}, cells(r0_125="no", r0_5="yes"))
    assert kept.startswith(LEARNER_MISSED) and "kept" in kept


def _fake_sweep(folder: Path, runs: list[dict], cells: list[dict]) -> Path:
    """A report's folder: summary.csv (one row per run) and per_task.csv (one row per cell)."""
    folder.mkdir(parents=True)
    write_csv(folder / "summary.csv", runs, list(runs[0]))
    write_csv(folder / "per_task.csv", cells, list(cells[0]))
    return folder


def test_the_learner_budget_rows_are_the_runs_medians_beside_the_authors(tmp_path):
    from results_tables.budget import learner_budget_rows

    runs = [
        {"algo": "crossq", "steps": s, "updates": u, "wall_seconds": w, "reward": "orca"}
        for s, u, w in [(150_000, 18_000, 300), (150_000, 19_000, 420), (152_000, 76_000, 900)]
    ]
    sweep = _fake_sweep(tmp_path / "sweep", runs, [{"score": "x"}])
    authors = {"learner": "DDPG", "steps": "1M", "updates": "~500k"}
    comparisons = [
        {"label": "ours", "sweep": sweep, "learner": "CrossQ", "authors": authors},
        {"label": "missing", "sweep": tmp_path / "none", "learner": "-", "authors": authors},
    ]
    (row,) = learner_budget_rows(comparisons)
    # medians by hand: steps 150k; updates 19k; updates / steps 0.12, 0.1267, 0.5 -> 0.127
    assert row == {
        "comparison": "ours",
        "learner": "CrossQ",
        "runs": "3",
        "agent steps": "150k",
        "updates": "19k",
        "updates per step": "0.127",
        "run wall minutes, median [range]": "7.0 [5.0-15.0]",
        "authors' learner": "DDPG",
        "authors' steps": "1M",
        "authors' updates": "~500k",
    }


def test_a_budget_study_cell_learns_on_two_of_three_seeds_above_zero(tmp_path):
    from results_tables.budget import budget_study_rows

    values = {("push", "orca"): [0.0, 2.5, 4.0], ("push", "env"): [0.0, 0.0, 9.0]}
    runs = [
        {"task": t, "reward": r, "final_success_steps": v, "updates": 75_000, "wall_seconds": w}
        for (t, r), vs in values.items()
        for v, w in zip(vs, (600, 700, 650), strict=True)
    ]
    cells = [
        {"score": "final_success_steps", "task": t, "method": r, "mean": sum(vs) / 3}
        | {"ci_low": "0.0", "ci_high": str(max(vs))}
        for (t, r), vs in values.items()
    ]
    sweep = _fake_sweep(tmp_path / "ratio-0.5", runs, cells)
    sources = [{"sweep": sweep, "ratio": 0.5, "demo": "medium"}]
    rows = budget_study_rows(sources, published={"push": {"orca": 0.5}})
    by_reward = {r["reward"]: r for r in rows}
    assert by_reward["orca"]["seeds above 0"] == "2 of 3" and by_reward["orca"]["learns"] == "yes"
    assert by_reward["env"]["seeds above 0"] == "1 of 3" and by_reward["env"]["learns"] == "no"
    assert by_reward["orca"]["success steps [95% CI]"] == "2.17 [0.00, 4.00]"
    assert by_reward["orca"]["authors, 1M steps"] == "0.50" and by_reward["env"]["wall s"] == "650"
    assert by_reward["orca"]["updates"] == "75k"
    two_seeds = [r for r in runs if r["final_success_steps"] != 4.0]  # orca's third seed runs
    write_csv(sweep / "summary.csv", two_seeds, list(runs[0]))
    rows = {r["reward"]: r for r in budget_study_rows(sources)}
    assert rows["orca"]["learns"] == "pending" and rows["env"]["learns"] == "no"


def test_a_reward_that_misses_a_task_the_ceiling_learns_fails_and_otherwise_meets_its_limit(
    tmp_path,
):
    """Per task, each reward beside the env reward at the same budget: a majority of seeds
    above 0 learns; a reward that does not, on a task env learns, fails; on one env does not
    learn, it meets a task beyond the learner; undecided seeds read pending."""
    from results_tables.budget import ceiling_rows

    def runs(values: dict[tuple[str, str], list[float]]) -> list[dict]:
        return [
            {"task": t, "reward": r, "seed": k, "final_success_steps": v}
            for (t, r), vs in values.items()
            for k, v in enumerate(vs)
        ]

    env = {("push", "env"): [3.0, 0.0, 5.0], ("reach", "env"): [0.0, 0.0, 1.0]}
    cells = [
        {"score": "final_success_steps", "task": t, "method": "env", "mean": sum(vs) / 3}
        | {"ci_low": "0.0", "ci_high": str(max(vs))}
        for (t, _), vs in env.items()
    ]
    ceiling = _fake_sweep(tmp_path / "env", runs(env), cells)
    rewards = {
        ("push", "orca"): [1.0, 2.0, 0.0],  # learns
        ("push", "ot"): [0.0, 0.0, 4.0],  # 1 of 3: fails, env learns push
        ("reach", "orca"): [0.0, 0.0, 0.0],  # beyond: env 1 of 3
        ("reach", "ot"): [2.0],  # 1 of 1, two seeds to come: pending
    }
    sweep = _fake_sweep(tmp_path / "cpu", runs(rewards), [{"score": "x"}])
    sources = [{"sweep": sweep, "demo": "medium", "ceiling": ceiling}]
    push, reach, total = ceiling_rows(sources, methods=["orca", "ot", "dtw"])
    assert push["env learns"] == "yes" and push["env seeds above 0"] == "2 of 3"
    assert push["env [95% CI]"] == "2.67 [0.00, 5.00]"
    assert (push["orca"], push["ot"], push["dtw"]) == ("yes (2 of 3)", "fails (1 of 3)", "-")
    assert reach["env learns"] == "no"
    assert (reach["orca"], reach["ot"]) == ("beyond (0 of 3)", "pending (1 of 1)")
    assert total["task"] == "2 tasks" and total["env learns"] == "1 of 2"
    assert (total["orca"], total["ot"], total["dtw"]) == (
        "yes 1, beyond 1",
        "fails 1, pending 1",
        "",
    )
    # one seed a cell: env's one success on reach learns it, so orca's zeros there fail
    _, reach, _ = ceiling_rows(sources, methods=["orca", "ot"], seeds=1)
    assert reach["env learns"] == "yes"
    assert (reach["orca"], reach["ot"]) == ("fails (0 of 3)", "yes (1 of 1)")


def test_the_budget_decision_applies_the_rule_written_before_the_study(tmp_path):
    """docs/metaworld/budget-study.md's rule on hand-made records: a ratio qualifies when its
    ORCA IQM's CI lies above 0.125's; of those whose CI on the four tasks overlaps the best's,
    the smallest is chosen, and the rerun's cost is 150 runs x its median wall / 2 workers;
    with none qualifying the comparison stays at 0.125; a ratio short of runs is pending."""
    from results_tables.budget import budget_decision_rows

    tasks = ["door-lock", "basketball"]

    def sweep(name, values, wall):
        runs = [
            {"task": t, "reward": "orca", "seed": s, "final_success_steps": v, "wall_seconds": wall}
            for t, vs in zip(tasks, values, strict=True)
            for s, v in enumerate(vs)
        ]
        folder = tmp_path / name
        folder.mkdir()
        write_csv(folder / "summary.csv", runs, list(runs[0]))
        return {"sweep": folder, "ratio": name, "tasks": tasks}

    zeros = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    learned = [[5.0, 6.0, 7.0], [4.0, 5.0, 6.0]]
    base = sweep("0.125", zeros, 200)
    rows = budget_decision_rows(
        [base, sweep("0.5", learned, 1000), sweep("1.0", learned, 2000)], four=tasks, reps=200
    )
    by_ratio = {r["updates per step"]: r for r in rows}
    assert by_ratio["0.5"]["qualifies"] == by_ratio["1.0"]["qualifies"] == "yes"
    assert by_ratio["0.5"]["orca IQM [95% CI]"].startswith("5.50 [")  # trimmed: 5, 5, 6, 6
    assert by_ratio["0.5"]["0.125 on the same tasks"] == "0.00 [0.00, 0.00]"
    decision = by_ratio["decision"]
    assert decision["tasks"] == "0.5" and decision["median wall s"] == "1000"
    assert decision["note"] == "rerunning the comparison: 150 runs, ~21 h with 2"  # 150 x 1000 / 2

    for folder in ("0.5", "1.0"):
        (tmp_path / folder / "summary.csv").unlink()
        (tmp_path / folder).rmdir()
    rows = budget_decision_rows(
        [base, sweep("0.5", zeros, 1000), sweep("1.0", learned, 2000)], four=tasks, reps=200
    )
    by_ratio = {r["updates per step"]: r for r in rows}
    assert by_ratio["0.5"]["qualifies"] == "no" and by_ratio["decision"]["tasks"] == "1.0"

    (tmp_path / "1.0" / "summary.csv").unlink()
    rows = budget_decision_rows(
        [
            base,
            {"sweep": tmp_path / "0.5", "ratio": "0.5", "tasks": tasks},
            {"sweep": tmp_path / "1.0", "ratio": "1.0", "tasks": tasks},
        ],
        four=tasks,
        reps=200,
    )
    by_ratio = {r["updates per step"]: r for r in rows}
    assert by_ratio["0.5"]["qualifies"] == "no"  # decided beside a pending ratio: one header
    assert len({tuple(r) for r in rows}) == 1
    assert {k: v for k, v in by_ratio["1.0"].items() if v} == {
        "updates per step": "1.0",
        "tasks": ", ".join(tasks),
        "qualifies": "pending",
        "note": "0 of 6 runs",
    }
    assert by_ratio["decision"]["qualifies"] == "pending"
    rows = budget_decision_rows(
        [base, {"sweep": tmp_path / "0.5", "ratio": "0.5", "tasks": tasks}], four=tasks, reps=200
    )
    decision = {r["updates per step"]: r for r in rows}["decision"]
    assert decision["tasks"] == "0.125" and decision["qualifies"].startswith("no ratio qualifies")
