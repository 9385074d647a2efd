"""README tables are generated from their CSVs, and a stale one is caught."""

from pathlib import Path

import pytest

from seqreward.experiments.results_tables import (
    csv_text,
    markdown_table,
    render_tables,
    stale_derived,
    stale_tables,
)
from seqreward.io import write_csv

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("name", ["README.md", "docs/RESULTS.md"])
def test_every_results_table_matches_its_csv(name):
    if not (ROOT / name).is_file():
        pytest.skip(f"{name} does not exist")
    text = (ROOT / name).read_text()
    assert stale_tables(text, ROOT) == [], "run: .venv/bin/python scripts/render-results.py"


def test_derived_csvs_match_their_records():
    assert stale_derived(ROOT) == [], "run: .venv/bin/python scripts/render-results.py"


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
    with pytest.raises(ValueError, match=r"no column\(s\) \['z'\]"):
        markdown_table(tmp_path / "r.csv", ["z"])
    with pytest.raises(FileNotFoundError, match="regenerate"):
        markdown_table(tmp_path / "missing.csv")


def test_humanoid_sweep_table_pivots_the_report_and_adds_the_paper(tmp_path):
    from seqreward.experiments.results_tables import humanoid_sweep_rows

    sweep = tmp_path / "results" / "humanoid-cpu"
    sweep.mkdir(parents=True)
    header = "setting,score,task,method,n_seeds,seeds,mean,ci_low,ci_high,floor,steps\n"
    (sweep / "per_task.csv").write_text(
        header
        + "crossq,final_success,left-arm-out,sdtw+,2,9 1,0.75,0.5,1.0,0.5,100800\n"
        + "crossq,final_success,left-arm-out,ot,1,9,0.5,,,0.5,100800\n"
        + "crossq,final_standing_success,left-arm-out,sdtw+,2,9 1,0.25,0.0,0.5,0.5,100800\n"
    )
    (sweep / "aggregate.csv").write_text(
        "setting,score,method,tasks,runs_per_task,iqm,iqm_low,iqm_high,p_sdtw+_better,p_low,p_high\n"
        "crossq,final_success,sdtw+,1,2,0.75,0.5,1.0,,,\n"
        "crossq,final_success,ot,1,1,0.5,,,0.75,0.5,1.0\n"
    )
    rows = humanoid_sweep_rows(tmp_path)
    assert rows[0] == {
        "task": "left-arm-out",
        "sdtw+": "0.75 [0.50, 1.00] (n=2)",
        "ot": "0.50 (n=1)",
        "floor": "0.5",
    }
    assert rows[1]["sdtw+"] == "0.75 [0.50, 1.00]" and rows[2]["ot"] == "0.75 [0.50, 1.00]"
    assert rows[2]["sdtw+"] == "-"  # no P(SDTW+ > SDTW+)
    assert rows[3] == {"task": "paper, Fig. 7 (IQM)", "sdtw+": "0.917", "ot": "0.355", "floor": ""}
    standing = humanoid_sweep_rows(tmp_path, "final_standing_success")
    assert standing[0]["sdtw+"] == "0.25 [0.00, 0.50] (n=2)" and standing[0]["ot"] == "-"
    assert len(standing) == 3  # no paper row: the paper has no standing-aware score


def _write_sweep(tmp_path, curves, p_ot=("0.9", "0.7", "1.0")):
    """A hand-built results/humanoid-cpu: one task (left-arm-up), two seeds of SDTW+ and OT.

    ``curves[(method, seed)]`` lists ordered success at 20k, 40k, ... (plus one late evaluation
    between the last two, which the regular curve must skip).
    """
    sweep = tmp_path / "results" / "humanoid-cpu"
    summary = ["setting,task,reward,seed,final_success,path"]
    for (method, seed), curve in curves.items():
        run = sweep / "runs" / "left-arm-up" / method / f"s{seed}"
        run.mkdir(parents=True)
        steps = [20_160 * (k + 1) for k in range(len(curve))]
        lines = [f"{s},{v}" for s, v in zip(steps, curve, strict=True)]
        lines.insert(-1, f"{steps[-2] + 5_000},0.0")  # a late evaluation, not on the curve
        (run / "metrics.csv").write_text("step,success\n" + "\n".join(lines) + "\n")
        summary.append(f"crossq,left-arm-up,{method},{seed},{curve[-1]},{run.relative_to(sweep)}")
    (sweep / "summary.csv").write_text("\n".join(summary) + "\n")
    header = "setting,score,task,method,n_seeds,seeds,mean,ci_low,ci_high,floor,steps\n"
    (sweep / "per_task.csv").write_text(
        header
        + "crossq,final_success,left-arm-up,sdtw+,2,9 1,0.9,0.8,1.0,0.4,100800\n"
        + "crossq,final_success,left-arm-up,ot,2,9 1,0.5,0.4,0.6,0.4,100800\n"
    )
    (sweep / "aggregate.csv").write_text(
        "setting,score,method,tasks,runs_per_task,iqm,iqm_low,iqm_high,p_sdtw+_better,p_low,p_high\n"
        "crossq,final_success,ot,1,2,0.5,0.4,0.6," + ",".join(p_ot) + "\n"
        "crossq,final_success,sdtw+,1,2,0.9,0.8,1.0,,,\n"
    )
    (sweep / "sweep.json").write_text('{"rewards": ["sdtw+", "ot"]}')


def test_humanoid_claims_are_checked_against_the_records(tmp_path):
    from seqreward.experiments.results_tables import humanoid_budget_rows, humanoid_claim_rows

    curves = {
        ("sdtw+", 9): [0.5, 0.9, 0.9],
        ("sdtw+", 1): [0.5, 0.9, 0.9],
        ("ot", 9): [0.4, 1.0, 0.5],  # OT peaks at 0.8 (seed mean) and ends at 0.5: degrades
        ("ot", 1): [0.4, 0.6, 0.5],
    }
    _write_sweep(tmp_path, curves)
    claims = {r["paper's claim"]: r for r in humanoid_claim_rows(tmp_path)}
    top = claims["SDTW+ has the highest IQM success (Fig. 7)"]
    assert top["this sweep"] == "SDTW+ 0.90, OT 0.50" and top["verdict"] == "reproduces"
    gap = claims["SDTW+ beats OT by 56.2 points (Fig. 7)"]
    assert gap["this sweep"].startswith("0.90 - 0.50 = +0.40")
    assert gap["verdict"] == "reproduces (in sign)"
    # the paper has DTW+ best on left-arm-up; here only SDTW+ and OT ran
    assert claims["left-arm-up: DTW+ best (Fig. 8)"]["verdict"] == "other best (sdtw+)"
    stable = claims["SDTW+ trains more stably than the baselines (Sec. 4.3)"]
    # SDTW+'s mean curve 0.5, 0.9, 0.9 ends at its peak; OT's 0.4, 0.8, 0.5 drops 0.3
    assert (
        stable["this sweep"].endswith("SDTW+ 0.00, OT 0.30") and stable["verdict"] == "reproduces"
    )
    assert {r["seeds per task"] for r in claims.values()} == {"2"}
    # IQM CIs of half-width 0.1 each: the gap 0.4 clears sqrt(0.02) = 0.14 already at 2 seeds
    (budget,) = humanoid_budget_rows(tmp_path)
    assert budget["IQM gap SDTW+ - method"] == "+0.40"
    assert budget["seeds per task now"] == "2" and budget["gap CI half-width now"] == "0.14"
    assert budget["seeds per task to separate"] == "2"


def test_humanoid_claims_say_when_the_cis_do_not_separate(tmp_path):
    from seqreward.experiments.results_tables import humanoid_claim_rows

    flat = {(m, s): [0.5, 0.5, 0.5] for m in ("sdtw+", "ot") for s in (9, 1)}
    _write_sweep(tmp_path, flat, p_ot=("0.6", "0.4", "0.8"))
    claims = {r["paper's claim"]: r for r in humanoid_claim_rows(tmp_path)}
    assert claims["SDTW+ has the highest IQM success (Fig. 7)"]["verdict"] == (
        "SDTW+ highest, not separated from ot"
    )
    assert claims["SDTW+ beats OT by 56.2 points (Fig. 7)"]["verdict"] == (
        "not reproduced: not separated"
    )
    _write_sweep(tmp_path / "behind", flat, p_ot=("0.2", "0.1", "0.3"))
    claims = {r["paper's claim"]: r for r in humanoid_claim_rows(tmp_path / "behind")}
    assert claims["SDTW+ beats OT by 56.2 points (Fig. 7)"]["verdict"] == "refuted: OT ahead"


def test_visual_sweep_table_sits_beside_the_state_sdtw_plus(tmp_path):
    from seqreward.experiments.results_tables import visual_sweep_rows

    header = "setting,score,task,method,n_seeds,seeds,mean,ci_low,ci_high,floor,steps\n"
    runs_header = "task,reward,seed,last3_success\n"
    visual = tmp_path / "results" / "visual-cpu"
    visual.mkdir(parents=True)
    assert visual_sweep_rows(tmp_path) == []  # no report yet: nothing to derive
    (visual / "per_task.csv").write_text(
        header
        + "crossq,final_success,left-arm-out,sdtw+,2,9 1,0.9,0.8,1.0,0.5,201600\n"
        + "crossq,last3_success,left-arm-out,sdtw+,2,9 1,0.85,0.8,0.9,0.5,201600\n"
        + "crossq,final_success,left-arm-out,roboclip,1,9,0.4,,,0.5,201600\n"
    )
    (visual / "summary.csv").write_text(
        "task,reward,seed,last3_success,path\n"
        "left-arm-out,sdtw+,9,0.95,runs/s9\nleft-arm-out,sdtw+,1,0.75,runs/s1\n"
        "left-arm-out,roboclip,9,0.4,\n"
    )
    for seed, at_100k in ((9, 0.6), (1, 0.9)):  # the first evaluation at or past 100k counts
        (visual / "runs" / f"s{seed}").mkdir(parents=True)
        (visual / "runs" / f"s{seed}" / "metrics.csv").write_text(
            f"step,success\n80640,0.1\n100800,{at_100k}\n120000,0.2\n"
        )
    state = tmp_path / "results" / "humanoid-cpu"
    state.mkdir(parents=True)
    (state / "per_task.csv").write_text(
        header
        + "crossq,final_success,left-arm-out,sdtw+,3,9 1 2,1.0,1.0,1.0,0.5,100800\n"
        + "crossq,final_success,left-arm-out,ot,3,9 1 2,0.9,0.8,1.0,0.5,100800\n"
        + "crossq,final_success,right-arm-up,sdtw+,3,9 1 2,0.5,0.4,0.6,0.4,100800\n"
    )
    (state / "summary.csv").write_text(runs_header + "left-arm-out,sdtw+,9,1.0\n")
    rows = visual_sweep_rows(tmp_path)
    # only the visual sweep's task, and only SDTW+ from the state sweep
    assert [(r["task"], r["reward"]) for r in rows] == [
        ("left-arm-out", "sdtw+ (visual)"),
        ("left-arm-out", "roboclip"),
        ("left-arm-out", "sdtw+ (state)"),
    ]
    assert rows[0]["final success"] == "0.90 [0.80, 1.00]"
    assert rows[0]["last-3 success"] == "0.85 [0.80, 0.90]"
    assert rows[0]["seeds with last-3 >= 0.9"] == "1/2" and rows[0]["steps"] == "202k"
    assert rows[0]["success at 100k"] == "0.75" and rows[1]["success at 100k"] == "-"
    assert rows[1]["last-3 success"] == "-" and rows[1]["final success"] == "0.40"
    assert rows[2]["seeds"] == "3" and rows[2]["seeds with last-3 >= 0.9"] == "1/1"


def test_visual_claims_read_the_from_video_sweep(tmp_path):
    from seqreward.experiments.results_tables import visual_claim_rows

    visual = tmp_path / "results" / "visual-cpu"
    visual.mkdir(parents=True)
    assert visual_claim_rows(tmp_path) == []  # no report yet
    header = "setting,score,task,method,n_seeds,seeds,mean,ci_low,ci_high,floor,steps\n"
    (visual / "per_task.csv").write_text(
        header
        + "crossq,final_success,left-arm-out,sdtw+,3,9 1 2,0.9,0.8,1.0,0.5,201600\n"
        + "crossq,final_success,left-arm-out,ot,3,9 1 2,0.95,0.9,1.0,0.5,201600\n"
        + "crossq,final_success,left-arm-out,roboclip,3,9 1 2,0.4,0.3,0.5,0.5,201600\n"
        + "crossq,final_success,left-arm-up,sdtw+,3,9 1 2,0.8,0.7,0.9,0.4,201600\n"
        + "crossq,final_success,left-arm-up,ot,3,9 1 2,0.6,0.5,0.7,0.4,201600\n"
        + "crossq,final_success,left-arm-up,roboclip,3,9 1 2,0.3,0.2,0.4,0.4,201600\n"
    )
    (visual / "aggregate.csv").write_text(
        "setting,score,method,tasks,runs_per_task,iqm,iqm_low,iqm_high,p_sdtw+_better,p_low,p_high\n"
        "crossq,final_success,sdtw+,2,3,0.85,0.8,0.9,,,\n"
        "crossq,final_success,ot,2,3,0.8,0.6,0.95,0.55,0.3,0.8\n"
        "crossq,final_success,roboclip,2,3,0.35,0.3,0.4,0.95,0.9,1.0\n"
    )
    (visual / "summary.csv").write_text(
        "task,reward,seed,last3_success\n"
        "left-arm-out,sdtw+,9,0.95\nleft-arm-out,sdtw+,1,0.85\nleft-arm-out,sdtw+,2,0.92\n"
    )
    claims = {r["paper's claim"]: r for r in visual_claim_rows(tmp_path)}
    ot = claims["SDTW+ beats OT, from video (Fig. 7)"]
    assert ot["this sweep"] == "IQM SDTW+ 0.85, OT 0.80; P(SDTW+ > OT) 0.55 [0.30, 0.80]"
    assert ot["verdict"] == "not reproduced: not separated"
    assert claims["RoboCLIP has the worst performance (Sec. 4.3)"]["verdict"] == "reproduces"
    out = claims["left-arm-out: SDTW+ above the other methods run here (Fig. 8)"]
    assert out["this sweep"] == "OT 0.95, SDTW+ 0.90, ROBOCLIP 0.40"
    assert out["verdict"] == "not reproduced: OT at or above SDTW+"
    up = claims["left-arm-up: SDTW+ above the other methods run here (Fig. 8)"]
    assert up["verdict"] == "same (by the mean)"
    goal_claim = "issue 12: visual SDTW+ last-3 success >= 0.9 on >= 2 of 3 left-arm-out seeds"
    goal = claims[goal_claim]
    assert goal["verdict"] == "met (2/3 seeds)"
    assert goal["this sweep"] == "last-3 per seed: 0.95, 0.85, 0.92"
    # later seeds: the goal stays on the three, the other seeds are counted beside it
    with (visual / "summary.csv").open("a") as f:
        f.write("left-arm-out,sdtw+,3,0.50\nleft-arm-out,sdtw+,4,0.99\nleft-arm-up,sdtw+,5,1.0\n")
    goal = {r["paper's claim"]: r for r in visual_claim_rows(tmp_path)}[goal_claim]
    assert goal["verdict"] == "met (2/3 seeds)"
    assert goal["this sweep"].endswith("; all 5 seeds: 3 >= 0.9 (mean 0.84)")


def test_inspect_returns_sum_the_per_step_rewards_of_each_seed(tmp_path):
    import json

    from seqreward.experiments.results_tables import inspect_return_rows

    inspect = tmp_path / "docs" / "visual" / "inspect"
    inspect.mkdir(parents=True)
    for seed, success, rewards in ((1, 0.5, (1.0, 2.0)), (9, 1.0, (2.0, 3.5))):
        run = tmp_path / "results" / "visual-cpu" / "runs" / "left-arm-out" / "sdtw+"
        (run / f"crossq-seed{seed}").mkdir(parents=True)
        (run / f"crossq-seed{seed}" / "summary.json").write_text(
            json.dumps({"final_success": success, "last3_success": success / 2})
        )
        for kind, scale in (("visual", 1), ("state", 10)):
            lines = [f"{k},{scale * r}" for k, r in enumerate(rewards)]
            path = inspect / f"left-arm-out_sdtw+_seed{seed}_{kind}.csv"
            path.write_text("step,sdtw+\n" + "\n".join(lines) + "\n")
    rows = inspect_return_rows(tmp_path)
    assert [r["seed"] for r in rows] == ["9", "1"]  # best final success first
    assert rows[1] == {
        "seed": "1",
        "final success": "0.50",
        "last-3 success": "0.25",
        "SDTW+ return, visual": "3",
        "SDTW+ return, state": "30",
    }
    # another sweep's task, policies trained with two rewards: a column names the reward
    run = tmp_path / "results" / "two" / "runs" / "left-arm-up" / "ot" / "crossq-seed4"
    run.mkdir(parents=True)
    run.joinpath("summary.json").write_text('{"final_success": 0.75, "last3_success": 0.7}')
    for kind in ("visual", "state"):
        path = inspect / f"two_left-arm-up_ot_seed4_{kind}.csv"
        path.write_text("step,sdtw+,ot\n0,1.5,9\n1,1.25,9\n")
    rows = inspect_return_rows(tmp_path, "two", "left-arm-up", ("sdtw+", "ot"), prefix="two_")
    assert rows == [
        {
            "trained with": "ot",
            "seed": "4",
            "final success": "0.75",
            "last-3 success": "0.70",
            "SDTW+ return, visual": "3",
            "SDTW+ return, state": "3",
        }
    ]
