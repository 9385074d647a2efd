"""The calibrated "will it train" chance: bins, shrinkage, leave-one-task-out and the
comparison with trivial predictors, each against a hand-computed case."""

import dataclasses
import json

import numpy as np
import pytest

from seqreward.diagnosis.calibration import (
    POOLED,
    Calibration,
    Cell,
    best_model,
    compare_predictors,
    evidence_bin,
    evidence_features,
    fit,
    fit_logistic,
    leave_one_task_out,
    load_calibration,
    save_calibrations,
)


def cell(task, trained, rank=1, margin=0.8, flags=(), method="orca", env="metaworld"):
    return Cell(env, task, method, rank, margin, tuple(flags), trained)


def test_each_row_falls_in_the_first_bin_its_evidence_fits():
    assert evidence_bin(1, 0.9, ["pays-stopping"]) == "flagged"  # a flag outranks a margin
    assert evidence_bin(3, -0.2, []) == "not first"
    assert evidence_bin(1, 0.49, []) == "first, narrow"
    assert evidence_bin(1, 0.5, []) == "first, wide"


def test_a_bins_chance_is_its_rate_shrunk_toward_the_base_rate():
    # 10 cells, 3 trained (base rate 0.3); "first, wide": 3 cells, 2 trained
    cells = [cell("a", True), cell("b", True), cell("c", False)]
    cells += [cell("d", True, margin=0.1), cell("e", False, margin=0.1)]
    cells += [cell(t, False, flags=["order-blind"]) for t in "fghij"]
    calibration = fit(cells, budget="150k steps")
    assert (calibration.cells, calibration.trained, calibration.base_rate) == (10, 3, 0.3)
    # wide (2 + 2 x 0.3) / (3 + 2) = 0.52; narrow (1 + 0.6) / 4 = 0.4; flagged 0.6 / 7; none: 0.3
    assert calibration.chance(1, 0.9, []) == (pytest.approx(0.52), 3)
    assert calibration.chance(1, 0.2, []) == (pytest.approx(0.4), 2)
    assert calibration.chance(1, 0.9, ["order-blind"])[0] == pytest.approx(0.6 / 7, abs=1e-4)
    assert calibration.chance(2, 0.3, []) == (pytest.approx(0.3), 0)
    text = calibration.describe(1, 0.9, [])
    assert text == "trains in ~0.52 of such cells (3 cells; base rate 0.30)"


def test_leave_one_task_out_predicts_each_task_from_the_others():
    cells = [cell("a", True), cell("a", True), cell("b", False), cell("c", True)]

    def base_rate(train):
        rate = np.mean([c.trained for c in train])
        return lambda c: rate

    # a: fitted on b, c (1 of 2); b: on a, a, c (3 of 3); c: on a, a, b (2 of 3)
    chances = leave_one_task_out(cells, base_rate)
    np.testing.assert_allclose(chances, [0.5, 0.5, 1.0, 2 / 3])
    with pytest.raises(ValueError, match="at least two tasks"):
        leave_one_task_out(cells[:2], base_rate)


def test_the_calibration_beats_the_trivial_predictors_only_where_the_evidence_tells():
    """Outcomes that follow the evidence (wide margins train, flagged rows do not, ORCA or
    not): the binned chance wins on hit rate and Brier. Outcomes that ignore it (every other
    task trains, whatever its evidence): it does not, and says so."""
    informative = []
    for k in range(12):
        method = "orca" if k % 2 else "ot"
        informative.append(cell(f"t{k}", True, margin=0.8, method=method))
        informative.append(cell(f"t{k}", False, flags=["pays-stopping"], method=method))
    rows = {r["predictor"]: r for r in compare_predictors(informative)}
    assert rows["calibrated (binned)"]["beats_trivial"] is True
    assert rows["calibrated (binned)"]["hit_rate"] == 1.0
    assert rows["all-no"]["hit_rate"] == 0.5 and rows["all-no"]["brier"] == 0.5
    assert rows["base rate"]["brier"] == pytest.approx(0.25, abs=0.01)
    noise = [
        cell(f"t{k}", k % 2 == 0, margin=0.8 if k % 4 < 2 else 0.1, flags=()) for k in range(24)
    ]
    rows = {r["predictor"]: r for r in compare_predictors(noise)}
    assert rows["calibrated (binned)"]["beats_trivial"] is False
    calibration = Calibration("b", 24, 12, fit(noise).bins, beats_trivial=False)
    assert calibration.describe(1, 0.8, []).endswith(
        "did not beat the trivial predictors out of sample"
    )


def test_a_saved_calibration_loads_per_env_else_pooled_and_none_is_none(tmp_path):
    metaworld = fit([cell("a", True), cell("b", False, rank=2)], budget="150k, 0.125")
    pooled = fit([cell("a", True), cell("c", True, env="nav")], budget="each env's")
    path = save_calibrations({"metaworld": metaworld, POOLED: pooled}, tmp_path / "c.json")
    assert load_calibration("metaworld", path) == metaworld
    assert load_calibration("reacher", path) == pooled  # a user's env: the pooled fit
    from seqreward.errors import UsageError

    with pytest.raises(UsageError, match="no calibration file"):  # a typo is said
        load_calibration("metaworld", tmp_path / "missing.json")


def test_the_diagnosis_table_prints_each_rewards_chance_and_the_recommendations_in_words():
    from seqreward.diagnosis import diagnose
    from seqreward.diagnosis.output import format_table
    from seqreward.distance import euclidean_distance

    demo = np.linspace(0.0, 1.0, 12)[:, None] * np.ones((1, 2))
    diagnosis = diagnose(demo, euclidean_distance, episode_length=12, methods=["sdtw+", "ot"])
    cells = [cell("a", True), cell("b", False, flags=["order-blind"]), cell("c", True, rank=2)]
    calibration = fit(cells, budget="150k agent steps, 0.125 updates per step")
    plain, calibrated = format_table(diagnosis), format_table(diagnosis, calibration)
    assert "trains" not in plain and "will it train" not in plain
    best = diagnosis.recommendation
    flags = [f for f in best["flags"].split(";") if f]
    chance = calibration.chance(best["rank"], best["margin"], flags)[0]
    shown = best.get("options") or best["temperature"]
    row = next(
        line
        for line in calibrated.splitlines()
        if line.startswith(best["method"] + " ") and shown in line
    )
    assert row.rstrip().endswith(f"~{chance:.2f}")  # the trains column, last
    expected = calibration.describe(best["rank"], best["margin"], flags)
    assert f"will it train? {expected}, at 150k agent steps, 0.125 updates per step" in calibrated


def test_the_calibration_script_writes_its_table_and_data_and_checks_them(tmp_path, capsys):
    """scripts/calibrate-diagnosis.py on a small validation file: a table row per scope and
    predictor, the shipped JSON per scope (an env with too few cells has none of its own),
    --check passing on what it wrote and failing on a changed cell. Each env's budget is read
    from its cells' sweep files (by hand: 150k steps at the default 0.125, CrossQ, 3 seeds), and
    a cell of another budget (a 100k-step, one-seed tuning sweep) is left out and named."""
    import csv

    module = _script("calibrate-diagnosis.py")
    experiments = tmp_path / "experiments"
    experiments.mkdir()
    sweeps = {
        "mw": "env: metaworld\ntasks: [button-press]\nrewards: [orca]\nseeds: [0, 1, 2]\n"
        "steps: 150000\n",
        "mw-tuning": "env: metaworld\ntasks: [button-press]\nrewards: [orca]\nseeds: [0]\n"
        "steps: 100000\n",
        "nv": "env: nav\ntasks: [variable-pace]\nrewards: [ot]\nseeds: [1]\nsteps: 2000\n",
    }
    for name, text in sweeps.items():
        (experiments / f"{name}.yaml").write_text(text)
    fields = ["sweep", "env", "task", "method", "rank", "margin", "flags", "learned"]
    orca = {"env": "metaworld", "method": "orca", "rank": 1, "margin": 0.8, "flags": ""}
    rows = [{"sweep": "mw", "task": f"t{k}", **orca, "learned": "yes"} for k in range(3)]
    rows.append({"sweep": "mw-tuning", "task": "t9", **orca, "learned": "no"})
    rows.append(
        {
            "sweep": "nv",
            "env": "nav",
            "task": "p",
            "method": "ot",
            "rank": 2,
            "margin": -0.1,
            "flags": "order-blind;pays-stopping",
            "learned": "no",
        }
    )

    def write_cells():
        with cells.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fields)
            writer.writeheader()
            writer.writerows(rows)

    cells = tmp_path / "validation.csv"
    write_cells()
    table, shipped = tmp_path / "calibration.csv", tmp_path / "calibration.json"
    args = ["--cells", str(cells), "--table", str(table), "--shipped", str(shipped)]
    args += ["--experiments", str(experiments), "--min-cells", "3"]
    assert module.main(args) == 0
    err = capsys.readouterr().err
    assert "metaworld: 1 cells of mw-tuning left out (100k agent steps" in err
    written = list(csv.DictReader(table.open()))
    assert [(r["scope"], r["predictor"]) for r in written][:3] == [
        ("metaworld", "calibrated (binned)"),
        ("metaworld", "calibrated (logistic)"),
        ("metaworld", "all-no"),
    ]
    assert {r["scope"] for r in written} == {"metaworld", POOLED}  # nav: 1 cell < 3
    metaworld = load_calibration("metaworld", shipped)
    assert metaworld.budget == "150k agent steps, 0.125 updates per step, crossq, 3 seeds"
    assert metaworld.cells == 3  # the tuning cell left out
    assert metaworld.model == "binned"  # Brier 0 ties: the simpler
    assert load_calibration("nav", shipped).cells == 4  # the pooled fit
    assert "nav: 2k agent steps, ppo, 1 seed" in load_calibration("nav", shipped).budget
    assert module.main([*args, "--check"]) == 0
    rows[0]["learned"] = "no"
    write_cells()
    assert module.main([*args, "--check"]) == 1


def test_the_logistic_fit_is_scikit_learns_ridge_logistic_regression():
    """fit_logistic's weights equal scikit-learn's L2 logistic regression on the same features
    (C = 1 / ridge, the intercept unpenalised), and a calibration with them gives the sigmoid
    of the features as its chance."""
    sklearn_linear = pytest.importorskip("sklearn.linear_model")
    rng = np.random.default_rng(0)
    cells = [
        cell(
            f"t{k}",
            bool(rng.random() < 0.2 + 0.6 * (k % 3 == 0)),
            rank=1 + (k % 4 == 1),
            margin=float(rng.uniform(-0.5, 1.0)),
            flags=("order-blind",) if k % 5 == 0 else (),
        )
        for k in range(40)
    ]
    weights = fit_logistic(cells, ridge=1.0)
    x = np.array([evidence_features(c.rank, c.margin, c.flags) for c in cells])[:, 1:]
    y = np.array([c.trained for c in cells])
    peer = sklearn_linear.LogisticRegression(C=1.0, tol=1e-12, max_iter=10_000).fit(x, y)
    np.testing.assert_allclose(weights, [peer.intercept_[0], *peer.coef_[0]], atol=1e-6)
    calibration = fit(cells, model="logistic")
    chance, _ = calibration.chance(1, 0.7, [])
    z = evidence_features(1, 0.7, []) @ np.array(calibration.weights)
    assert chance == pytest.approx(1 / (1 + np.exp(-z)), abs=1e-5)
    with pytest.raises(ValueError, match="model must be one of binned, logistic"):
        fit(cells, model="tree")


def test_evidence_that_never_varies_gives_the_logistic_model_the_base_rate():
    """With every cell's evidence the same, only the (unpenalised) intercept can explain the
    outcomes: the chance is the base rate."""
    cells = [cell(f"t{k}", k < 3) for k in range(10)]
    calibration = fit(cells, model="logistic")
    assert calibration.chance(1, 0.8, [])[0] == pytest.approx(0.3, abs=1e-6)
    # a model's output, not a share of the bin's cells: said so
    expected = "a chance of ~0.30 (a logistic fit on 10 cells; 10 in this bin; base rate 0.30)"
    assert calibration.describe(1, 0.8, []) == expected


def test_the_model_shipped_is_the_one_with_the_better_out_of_sample_brier():
    rows = [
        {"predictor": "calibrated (binned)", "brier": 0.2},
        {"predictor": "calibrated (logistic)", "brier": 0.18},
    ]
    assert best_model(rows) == "logistic"
    rows[1]["brier"] = 0.2  # a tie goes to the binned one, the simpler to read
    assert best_model(rows) == "binned"


def _script(name: str):
    """A module of the repository's ``scripts/NAME`` (its file name has a hyphen)."""
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / name
    module_spec = importlib.util.spec_from_file_location(name.replace("-", "_")[:-3], script)
    module = importlib.util.module_from_spec(module_spec)
    module_spec.loader.exec_module(module)
    return module


def _predict_fifty():
    return _script("predict-fifty.py")


def test_the_fifty_task_predictions_read_each_rewards_own_row_and_the_recommendation(tmp_path):
    """scripts/predict-fifty.py's rows from a hand-written diagnosis summary: ORCA, SDTW+ and
    TemporalOT at their own rows (no factor; not the grid's), the recommended
    reward added where it is none of them, each scored by the calibration's bin (chances by
    hand: first and wide 0.8, flagged 0.1, not first 0.3) and called at 0.5."""
    from seqreward.diagnosis.calibration import Calibration

    module = _predict_fifty()
    header = "method,temperature,factor,options,rank,ranked,margin,flags,recommended\n"
    lines = [
        "orca,tau=0.3,,tau=0.3,1,8,0.9,,False",
        "orca,tau=0.03,0.1,tau=0.03,1,8,0.2,,False",  # a grid row: not the reward's own
        "sdtw+,gamma=0.1,,gamma=0.1,1,8,0.5,pays-stalling,False",
        "temporal-ot,eps=0.03,,eps=0.03,3,8,-0.2,,False",
        "dtw,tau=0.5,3.0,tau=0.5,1,8,0.7,,True",
    ]
    summary = tmp_path / "summary.csv"
    summary.write_text(header + "\n".join(lines) + "\n")
    bins = {
        "first, wide": {"cells": 10, "trained": 8, "chance": 0.8},
        "first, narrow": {"cells": 4, "trained": 2, "chance": 0.5},
        "not first": {"cells": 6, "trained": 2, "chance": 0.3},
        "flagged": {"cells": 9, "trained": 1, "chance": 0.1},
    }
    calibration = Calibration(budget="test", cells=29, trained=13, bins=bins)
    rows = module.prediction_rows({"a": summary}, calibration)
    got = [
        (r["reward"], r["trained_as"], r["options"], r["chance"], r["call"], r["recommended"])
        for r in rows
    ]
    assert got == [
        ("orca", "orca", "tau=0.3", "0.80", "learns", ""),
        ("sdtw+", "sdtw+", "gamma=0.1", "0.10", "does not learn", ""),
        ("temporal-ot", "temporal-ot", "eps=0.03", "0.30", "does not learn", ""),
        ("dtw", "auto", "tau=0.5", "0.80", "learns", "yes"),  # trained by --reward auto
    ]
    assert {r["base_rate"] for r in rows} == {"0.45"}  # 13 of 29


def _record(folder, seed, score, config=None):
    run = folder / f"crossq-seed{seed}"
    run.mkdir(parents=True)
    (run / "summary.json").write_text(json.dumps({"seed": seed, "final_success_steps": score}))
    if config is not None:
        (run / "config.json").write_text(json.dumps({"config": config}))


def test_the_fifty_task_predictions_are_scored_against_their_runs_and_the_trivial_predictors(
    tmp_path,
):
    """scripts/predict-fifty.py's score, by hand on two tasks, each run at its row's options.
    Task a is decided: ORCA (called
    learns) is above 0 on one seed of two, not a majority, and env learns the task, so the
    reward fails; SDTW+ (called not) learns: under-called; TemporalOT a hit; the recommended
    DTW, trained by --reward auto, a hit and the trained best. Task b has one seed: pending.
    Hit rates and Brier scores by hand: calibrated 2/4, (0.64 + 0.81 + 0.09 + 0.04) / 4;
    all-no 2/4, 2/4; ORCA-only 1/4, 3/4; base rate 0.45 2/4, (2 x 0.2025 + 2 x 0.3025) / 4."""
    module = _predict_fifty()

    def prediction(task, reward, trained_as, options, chance, recommended=""):
        call = "learns" if chance >= 0.5 else "does not learn"
        return {
            "task": task,
            "reward": reward,
            "trained_as": trained_as,
            "options": options,
            "recommended": recommended,
            "chance": f"{chance:.2f}",
            "base_rate": "0.45",
            "call": call,
            "rank": "1",
            "flags": "",
        }

    from seqreward.diagnosis.core import RewardVariant
    from seqreward.envs.metaworld.run import MetaWorldConfig, reward_options, trained_config

    def trained(task, reward):  # a run's config as `train metaworld --reward R` makes it
        config = trained_config(MetaWorldConfig(task=task), reward)
        described = RewardVariant(reward, reward_options(config, reward)).described_options
        return dataclasses.asdict(config), described

    a, b = "button-press", "door-open"
    (orca, orca_options), (sdtw, sdtw_options), (tot, tot_options) = (
        trained(a, r) for r in ("orca", "sdtw+", "temporal-ot")
    )
    predictions = [
        prediction(a, "orca", "orca", orca_options, 0.8),
        prediction(a, "sdtw+", "sdtw+", sdtw_options, 0.1),
        prediction(a, "temporal-ot", "temporal-ot", tot_options, 0.3),
        prediction(a, "dtw", "auto", "tau=0.5", 0.8, recommended="yes"),
        prediction(b, "orca", "orca", orca_options, 0.8, recommended="yes"),
    ]
    runs = tmp_path / "runs"
    scores = [(5, 1, 0, 4, 3), (0, 2, 0, 6, 2)]
    for seed, (orca_score, sdtw_score, tot_score, auto_score, env_score) in enumerate(scores):
        _record(runs / a / "orca", seed, orca_score, orca)
        _record(runs / a / "sdtw+", seed, sdtw_score, sdtw)
        _record(runs / a / "temporal-ot", seed, tot_score, tot)
        choice = {"reward": "dtw", "reward_options": {"tau": 0.5}}
        _record(tmp_path / "auto" / "runs" / a / "auto", seed, auto_score, choice)
        _record(runs / a / "env", seed, env_score)
    _record(runs / b / "orca", 0, 7.0, trained(b, "orca")[0])
    rows = module.score_rows(predictions, tmp_path)
    got = [(r["reward"], r["learned"], r["verdict"], r["kind"]) for r in rows]
    assert got == [
        ("orca", "no", "miss", "the reward fails (env learns the task)"),
        ("sdtw+", "yes", "miss", "under-called"),
        ("temporal-ot", "no", "hit", ""),
        ("dtw", "yes", "hit", ""),
        ("orca", "", "", ""),
    ]
    assert rows[0]["per_seed"] == "5.0, 0.0" and rows[4]["per_seed"] == "7.0, -"
    summary = {r["predictor"]: r for r in module.score_summary(rows)}
    assert {k: (r["hits"], r["decided"]) for k, r in summary.items()} == {
        "calibrated": (2, 4),
        "all-no": (2, 4),
        "ORCA-only": (1, 4),
        "base rate": (2, 4),
        "recommendation": (1, 1),  # task a: DTW the trained best; task b undecided
    }
    briers = {k: float(summary[k]["brier"]) for k in ("calibrated", "all-no", "ORCA-only")}
    assert briers == pytest.approx({"calibrated": 0.395, "all-no": 0.5, "ORCA-only": 0.75})
    assert float(summary["base rate"]["brier"]) == pytest.approx(0.2525, abs=1e-4)
    assert f"{a} orca (tau=0.3; called learns at 0.80" in summary["calibrated"]["detail"]
    # the recommendation beside the task's best row: here it is the best (DTW 5.000 [4, 6])
    assert (
        summary["recommendation"]["detail"] == f"{a} dtw (tau=0.5) 5.000 [4.000, 6.000]: the best"
    )
    assert sdtw_options == "gamma=0.1, tau=0.1, transform=exp"  # SDTW+'s tuned row, by hand
    # the binary verdict (rank 1, no flag) from the predictions' evidence: TemporalOT flagged
    predictions[2] |= {"flags": "pays-stopping"}
    binary = {r["predictor"]: r for r in module.score_summary(rows, predictions)}
    binary = binary["binary verdict"]  # calls ORCA, SDTW+, DTW learn, TemporalOT not: 3 of 4
    assert (binary["hits"], binary["decided"], float(binary["brier"])) == (3, 4, 0.25)
    # an auto run that chose another reward tests another row: refused, not scored
    other = tmp_path / "other"
    elsewhere = choice | {"reward_options": {"tau": 5.0}}
    _record(other / "auto" / "runs" / a / "auto", 0, 1.0, elsewhere)
    with pytest.raises(SystemExit, match="trained dtw \\(tau=5\\), not the predicted dtw"):
        module.score_rows(predictions[3:4], other)


def test_the_fifty_task_score_checks_each_rows_options_ties_and_the_committed_call(tmp_path):
    """A run of a reward at other options than its predicted row (a sweep without the tuned
    per_reward: ORCA at the config's tau 0.1, predicted at 0.3) is refused, at them it is
    scored; a recommendation whose best seed reaches the best row's lowest is a tie, counted;
    the calibrated hits count the committed call (made on the unrounded chance, 0.496 shown
    as 0.50 and called "does not learn"), not the rounded chance."""
    from seqreward.envs.metaworld.run import MetaWorldConfig

    module = _predict_fifty()
    task = "button-press"
    sdtw_row = "gamma=0.2, tau=0.1, transform=exp"  # by hand: the config's tau and transform too
    rows = [
        {"task": task, "reward": "orca", "trained_as": "orca", "options": "tau=0.3"},
        {"task": task, "reward": "sdtw+", "trained_as": "sdtw+", "options": sdtw_row},
    ]
    for row, call in zip(rows, ("does not learn", "learns"), strict=True):
        row |= {"recommended": "yes" if row["reward"] == "orca" else "", "call": call}
        row |= {"chance": "0.50", "base_rate": "0.30"}
    runs = tmp_path / "runs" / task
    sdtw_config = MetaWorldConfig(task=task, reward="sdtw+", reward_options={"gamma": 0.2})
    sdtw_config = dataclasses.asdict(sdtw_config)  # its options as the diagnosis describes them
    for seed, (orca, sdtw) in enumerate([(4.0, 3.0), (1.0, 6.0)]):
        config = dataclasses.asdict(MetaWorldConfig(task=task, reward="orca", tau_reward=0.3))
        _record(runs / "orca", seed, orca, config)
        _record(runs / "sdtw+", seed, sdtw, sdtw_config)
    scored = module.score_rows(rows, tmp_path)
    assert [(r["learned"], r["verdict"]) for r in scored] == [("yes", "miss"), ("yes", "hit")]
    summary = {r["predictor"]: r for r in module.score_summary(scored)}
    assert (summary["calibrated"]["hits"], summary["calibrated"]["decided"]) == (1, 2)
    assert summary["recommendation"]["hits"] == 1  # ORCA's best 4.0 reaches SDTW+'s lowest 3.0
    tie = "orca (tau=0.3) 2.500 [1.000, 4.000]: tied (best sdtw+ 4.500 [3.000, 6.000])"
    assert summary["recommendation"]["detail"] == f"{task} {tie}"
    below = [scored[0] | {"high": "2.900"}, scored[1]]  # ORCA's best seed under SDTW+'s lowest
    behind = {r["predictor"]: r for r in module.score_summary(below)}["recommendation"]
    assert behind["hits"] == 0 and behind["detail"].endswith(
        ": behind (best sdtw+ 4.500 [3.000, 6.000])"
    )
    untuned = tmp_path / "untuned"
    config = dataclasses.asdict(MetaWorldConfig(task=task, reward="orca"))  # tau_reward 0.1
    _record(untuned / "runs" / task / "orca", 0, 4.0, config)
    with pytest.raises(SystemExit, match=r"trained orca \(tau=0.1\), not the predicted orca"):
        module.score_rows(rows[:1], untuned)


def test_the_fifty_task_sweeps_train_the_committed_predictions_rows(tmp_path):
    """experiments/metaworld-fifty.yaml trains each predicted reward row (ORCA, SDTW+ and
    TemporalOT) at the options its row scored, on the predictions' tasks, beside env; the auto
    sweep runs --reward auto on exactly the tasks whose recommended row is none of them."""
    import csv
    import dataclasses

    from seqreward.experiments.sweep.schema import load_sweep

    module = _predict_fifty()
    rows = list(csv.DictReader(module.PREDICTIONS.open()))
    assert {r["task"] for r in rows} == set(module.TASKS)
    experiments = module.REPO / "experiments"
    runs = load_sweep(experiments / "metaworld-fifty.yaml").runs(tmp_path)
    trains = {
        (run.task, run.reward): module.trained_variant(dataclasses.asdict(run.config), auto=False)
        for run in runs
        if run.reward != "env"
    }
    own = {
        (r["task"], r["reward"]): (r["reward"], r["options"])
        for r in rows
        if r["trained_as"] != "auto"
    }
    assert trains == own
    assert {run.reward for run in runs} == {*module.REWARDS, "env"}
    assert {run.seed for run in runs} == set(module.SEEDS)
    auto = load_sweep(experiments / "metaworld-fifty-auto.yaml").runs(tmp_path / "auto")
    assert {run.reward for run in auto} == {"auto"}
    assert {run.task for run in auto} == {r["task"] for r in rows if r["trained_as"] == "auto"}
    assert {run.seed for run in auto} == set(module.SEEDS)
    learner = {"steps", "updates_per_step", "algo", "misalign", "sections", "misalign_seed"}
    learner |= {"eval_every", "eval_episodes", "late_evals", "threads", "n_envs"}
    assert {
        json.dumps({k: v for k, v in dataclasses.asdict(r.config).items() if k in learner})
        for r in runs + auto
    } == {json.dumps({k: v for k, v in dataclasses.asdict(runs[0].config).items() if k in learner})}


def test_the_shipped_calibration_and_the_fifty_predictions_are_what_the_scripts_make():
    """The committed calibration (docs/diagnosis/calibration.csv, the package's
    calibration.json) is the fit of the committed validation cells, and
    docs/diagnosis/predictions-fifty.csv is what the committed diagnoses and that calibration
    give (``--check`` of both scripts)."""
    assert _script("calibrate-diagnosis.py").main(["--check"]) == 0
    assert _predict_fifty().predict(check=True) == 0
