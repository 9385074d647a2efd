"""`seqreward report`: statistics against independent computations, robustness, HTML rendering."""

import csv
import dataclasses
import itertools
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import scipy.stats

from seqreward.envs.humanoid.run import HumanoidConfig
from seqreward.envs.nav.run import NavConfig
from seqreward.evaluation.statistics import (
    bootstrap_mean_ci,
    curve_band,
    improvement_estimates,
    interquartile_mean,
    iqm_estimates,
    probability_of_improvement,
)
from seqreward.experiments.report import discover_runs, write_report

TASKS = ["both-arms-out", "left-arm-out", "left-arm-up"]
# Known final successes, (seeds, tasks) per method.
SCORES = {
    "sdtw+": np.array([[0.9, 0.8, 0.3], [1.0, 0.6, 0.5], [0.7, 0.9, 0.4], [1.0, 1.0, 0.2]]),
    "ot": np.array([[0.5, 0.8, 0.3], [0.4, 0.2, 0.6], [0.9, 0.1, 0.4], [0.3, 0.5, 0.1]]),
}


def fake_run(
    path: Path,
    config,
    final: float,
    steps: int = 4000,
    gif: bool = False,
    standing: float | None = None,
) -> None:
    """A run directory as a nav or humanoid run writes it, with a known final success
    (four evaluations rising linearly from 0) and, given ``standing``, a known final standing
    ordered success with its ``last3`` mean in the summary, as a humanoid run writes them."""
    path.mkdir(parents=True)
    (path / "config.json").write_text(json.dumps({"config": dataclasses.asdict(config)}))
    grid = np.linspace(steps / 4, steps, 4).astype(int)
    columns = {"step": grid, "success": np.linspace(0, final, 4)}
    if standing is not None:
        columns["standing_success"] = np.linspace(0, standing, 4)
    columns["wall_seconds"] = grid / 100
    with (path / "metrics.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(list(columns))
        writer.writerows(zip(*columns.values(), strict=True))
    summary = {
        "task": getattr(config, "task", None),
        "reward": config.reward,
        "seed": config.seed,
        "steps": steps,
        "final_success": final,
        "wall_seconds": 40.0 + config.seed,
        "steps_per_second": steps / (40.0 + config.seed),
        "reward_share": 0.01,
    }
    if standing is not None:
        summary["final_standing_success"] = standing
        summary["last3_standing_success"] = float(np.mean(columns["standing_success"][-3:]))
    (path / "summary.json").write_text(json.dumps(summary))
    if gif:
        import imageio.v3 as iio

        frames = np.zeros((3, 16, 24, 3), dtype=np.uint8)
        frames[:, 4:12, 6:18, 0] = 255
        iio.imwrite(path / "policy.gif", frames, duration=100, loop=0)


def humanoid_tree(root: Path, seeds=range(4), gif: bool = False, standing: bool = False) -> None:
    for method, scores in SCORES.items():
        for j, task in enumerate(TASKS):
            for i in seeds:
                config = HumanoidConfig(task=task, reward=method, seed=i, steps=4000)
                run = root / "runs" / task / method / f"sac-seed{i}"
                up = float(STANDING[method][i, j]) if standing else None
                fake_run(run, config, float(scores[i, j]), gif=gif and i == 0, standing=up)


# Known final standing ordered successes: the success where the episodes ended standing, else 0.
STANDING = {
    "sdtw+": SCORES["sdtw+"] * np.array([[1, 0, 1], [1, 1, 0], [0, 1, 1], [1, 1, 1]]),
    "ot": SCORES["ot"] * np.array([[0, 0, 1], [1, 0, 0], [0, 0, 1], [0, 1, 0]]),
}


def read_csv(path: Path, score: str | None = None) -> list[dict[str, str]]:
    """The rows of a report CSV; with ``score``, only that score's rows."""
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    return [r for r in rows if score is None or r["score"] == score]


def hand_iqm(matrix: np.ndarray) -> float:
    return float(scipy.stats.trim_mean(matrix.ravel(), 0.25))


def hand_probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) + P(X = Y) / 2 over all run pairs, per task, averaged over tasks."""
    per_task = []
    for t in range(x.shape[1]):
        diff = x[:, t][:, None] - y[:, t][None, :]
        per_task.append(np.mean((diff > 0) + 0.5 * (diff == 0)))
    return float(np.mean(per_task))


def stratified_quantiles(statistic, matrices, reps: int = 20_000) -> np.ndarray:
    """The 0.5, 5, 95 and 99.5% quantiles of ``statistic(*matrices)`` when each (runs, tasks)
    matrix has its runs redrawn with replacement within every task, independently.
    ``statistic`` takes the resamples stacked, (reps, runs, tasks) each, and gives (reps,)."""
    rng = np.random.default_rng(7)
    drawn = [
        np.take_along_axis(m[None], rng.integers(0, m.shape[0], (reps, *m.shape)), axis=1)
        for m in matrices
    ]
    return np.percentile(statistic(*drawn), [0.5, 5, 95, 99.5])


def stacked_iqm(x: np.ndarray) -> np.ndarray:
    return scipy.stats.trim_mean(x.reshape(len(x), -1), 0.25, axis=1)


def stacked_probability_of_improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    diff = x[:, :, None, :] - y[:, None, :, :]  # (reps, runs of x, runs of y, tasks)
    return ((diff > 0) + 0.5 * (diff == 0)).mean(axis=(1, 2, 3))  # same runs on every task


def assert_within_window(low: float, high: float, window: np.ndarray, slack: float = 1e-4):
    """A percentile-bootstrap 95% CI from fewer resamples than the reference's: its bounds fall
    within the reference's 0.5-5% and 95-99.5% quantiles, which a CI of another procedure
    (normal, over the wrong axis, without the stratification) misses."""
    assert window[0] - slack <= low <= window[1] + slack, (low, window)
    assert window[2] - slack <= high <= window[3] + slack, (high, window)


def test_tables_match_hand_computations(tmp_path):
    humanoid_tree(tmp_path)
    write_report(tmp_path, reps=1000)

    rows = read_csv(tmp_path / "summary.csv")
    assert len(rows) == 24
    for column in ("task", "reward", "seed", "algo", "final_success", "wall_seconds"):
        assert column in rows[0]
    assert {"steps_per_second", "reward_share"} <= set(rows[0])
    row = next(r for r in rows if r["task"] == "left-arm-up" and r["reward"] == "ot")
    assert row["algo"] == "sac" and row["setting"] == "sac"
    assert float(row["final_success"]) == pytest.approx(SCORES["ot"][0, 2])  # seed 0 listed first

    per_task = read_csv(tmp_path / "per_task.csv", "final_success")
    assert len(per_task) == 6
    for r in per_task:
        values = SCORES[r["method"]][:, TASKS.index(r["task"])]
        assert float(r["mean"]) == pytest.approx(values.mean(), abs=1e-4)
        # the bootstrap over seeds, enumerated exactly (all 4^4 equally likely resamples): the
        # reported bounds (1000 random resamples) sit within its 0.5-5% and 95-99.5% quantiles
        resamples = np.array(list(itertools.product(values, repeat=len(values))))
        exact = np.percentile(resamples.mean(axis=1), [0.5, 5, 95, 99.5])
        assert_within_window(float(r["ci_low"]), float(r["ci_high"]), exact)

    aggregate = {r["method"]: r for r in read_csv(tmp_path / "aggregate.csv", "final_success")}
    for method, matrix in SCORES.items():
        assert float(aggregate[method]["iqm"]) == pytest.approx(hand_iqm(matrix), abs=1e-4)
        window = stratified_quantiles(stacked_iqm, [matrix])  # runs resampled within each task
        r = aggregate[method]
        assert_within_window(float(r["iqm_low"]), float(r["iqm_high"]), window)
    poi = hand_probability_of_improvement(SCORES["sdtw+"], SCORES["ot"])
    assert float(aggregate["ot"]["p_sdtw+_better"]) == pytest.approx(poi, abs=1e-4)
    # each method's runs resampled within each task, independently of the other's (rliable's
    # StratifiedIndependentBootstrap, written out by hand)
    pair = [SCORES["sdtw+"], SCORES["ot"]]
    window = stratified_quantiles(stacked_probability_of_improvement, pair)
    assert_within_window(float(aggregate["ot"]["p_low"]), float(aggregate["ot"]["p_high"]), window)
    assert aggregate["sdtw+"]["p_sdtw+_better"] == ""  # not compared with itself

    md = (tmp_path / "report.md").read_text()
    assert "| left-arm-up | ot | 4 |" in md and "Compute" in md
    for name in ("aggregate_sac.png", "curves_sac.png"):
        assert (tmp_path / "report_figures" / name).stat().st_size > 5_000
        assert f"report_figures/{name}" in md


def test_a_sweep_of_more_seeds_inside_another_pools_into_its_cells(tmp_path):
    # seeds 0-1 in the sweep folder, 2-3 in a folder inside it (another sweep file's --out)
    humanoid_tree(tmp_path / "nested", seeds=range(2))
    humanoid_tree(tmp_path / "nested" / "seeds-2-3", seeds=range(2, 4))
    humanoid_tree(tmp_path / "flat", seeds=range(4))
    for root in ("nested", "flat"):
        write_report(tmp_path / root, reps=500)
    for name in ("per_task.csv", "aggregate.csv"):
        nested, flat = (read_csv(tmp_path / root / name) for root in ("nested", "flat"))
        assert nested == flat and len(nested) > 0
    rows = read_csv(tmp_path / "nested" / "summary.csv")
    assert {r["setting"] for r in rows} == {"sac"} and len(rows) == 24


def test_standing_aware_and_last_three_scores_match_hand_computations(tmp_path):
    humanoid_tree(tmp_path, standing=True)
    write_report(tmp_path, reps=500)
    rows = read_csv(tmp_path / "summary.csv")
    row = next(r for r in rows if r["task"] == "left-arm-out" and r["reward"] == "ot")
    assert float(row["final_standing_success"]) == pytest.approx(STANDING["ot"][0, 1], abs=1e-4)
    # four evaluations rising linearly to the final value: the last three average 2/3 of it
    assert float(row["last3_success"]) == pytest.approx(SCORES["ot"][0, 1] * 2 / 3, abs=1e-4)
    assert row["final_varied_success"] == ""  # not evaluated: empty, not zero

    for score, truth in [
        ("final_standing_success", STANDING),
        ("last3_standing_success", {m: v * 2 / 3 for m, v in STANDING.items()}),
        ("last3_success", {m: v * 2 / 3 for m, v in SCORES.items()}),
    ]:
        for r in read_csv(tmp_path / "per_task.csv", score):
            values = truth[r["method"]][:, TASKS.index(r["task"])]
            assert float(r["mean"]) == pytest.approx(values.mean(), abs=1e-4), score
        aggregate = {r["method"]: r for r in read_csv(tmp_path / "aggregate.csv", score)}
        for method, matrix in truth.items():
            assert float(aggregate[method]["iqm"]) == pytest.approx(hand_iqm(matrix), abs=1e-4)
        poi = hand_probability_of_improvement(truth["sdtw+"], truth["ot"])
        assert float(aggregate["ot"]["p_sdtw+_better"]) == pytest.approx(poi, abs=1e-4)
    assert not read_csv(tmp_path / "aggregate.csv", "final_varied_success")  # no such runs

    md = (tmp_path / "report.md").read_text()
    assert "| task | method | seeds | success | success, last 3 | standing |" in md
    figures = tmp_path / "report_figures"
    for name in ("aggregate_sac_final_standing_success.png", "curves_sac_standing_success.png"):
        assert (figures / name).stat().st_size > 5_000 and f"report_figures/{name}" in md
    assert not (figures / "curves_sac_varied_success.png").exists()


def test_report_from_a_fresh_clone_of_the_committed_records(tmp_path):
    """A sweep directory committed with the repository's .gitignore: the clone holds only the
    small records, reports the same tables and its sweep skips every recorded run."""
    from seqreward.experiments.sweep import plan_sweep, sweep_from_mapping

    if shutil.which("git") is None:
        pytest.skip("no git")
    repo = tmp_path / "repo"
    repo.mkdir()
    shutil.copy(Path(__file__).resolve().parents[1] / ".gitignore", repo / ".gitignore")
    spec = {"env": "humanoid", "tasks": TASKS, "rewards": list(SCORES), "seeds": [0, 1]}
    sweep = sweep_from_mapping({**spec, "steps": 4000, "algo": "crossq"})
    out = repo / "results" / "humanoid-cpu"
    (out).mkdir(parents=True)
    (out / "sweep.json").write_text(json.dumps(sweep.to_dict()))
    heavy = ["model.zip", "checkpoint/state.pkl", "checkpoint/replay_buffer.pkl"]
    heavy += ["tb/crossq_1/events.out.tfevents.1", "rollout_geom_xpos.npy", "rollout.gif"]
    for run in sweep.runs(out):
        j = TASKS.index(run.task)
        up = float(STANDING[run.reward][run.seed, j])
        fake_run(
            run.path, run.config, float(SCORES[run.reward][run.seed, j]), gif=True, standing=up
        )
        for name in heavy:
            (run.path / name).parent.mkdir(parents=True, exist_ok=True)
            (run.path / name).write_bytes(b"x" * 1000)
    (out / ".sweep.lock").touch()
    write_report(out, reps=200)

    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "init.defaultBranch=main"]
    subprocess.run([*git, "init", "-q", str(repo)], check=True)
    subprocess.run([*git, "-C", str(repo), "add", "."], check=True)
    subprocess.run([*git, "-C", str(repo), "commit", "-q", "-m", "records"], check=True)
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(repo), str(clone)], check=True)
    tracked = subprocess.run(
        ["git", "-C", str(clone), "ls-files"], capture_output=True, text=True, check=True
    ).stdout.split()
    names = {Path(t).name for t in tracked}
    assert {"sweep.json", "config.json", "summary.json", "metrics.csv", "report.md"} <= names
    assert {"per_task.csv", "aggregate.csv", "summary.csv", "aggregate_crossq.png"} <= names
    for name in ("model.zip", "state.pkl", "replay_buffer.pkl", "events.out.tfevents.1"):
        assert name not in names
    assert not names & {"policy.gif", "rollout.gif", "rollout_geom_xpos.npy", "report.html"}
    assert ".sweep.lock" not in names
    assert sum(1 for t in tracked if t.endswith("/config.json")) == len(sweep.runs(out))

    cloned = clone / "results" / "humanoid-cpu"
    for name in ("summary.csv", "per_task.csv", "aggregate.csv"):
        (cloned / name).unlink()
    write_report(cloned, reps=200)
    for name in ("summary.csv", "per_task.csv", "aggregate.csv"):
        assert (cloned / name).read_text() == (out / name).read_text(), name
    assert {status for _, status in plan_sweep(sweep, cloned)} == {"done"}


def test_iqm_interval_agrees_with_an_independent_stratified_bootstrap():
    """rliable's CI against numpy: resample the runs of each task with replacement."""
    (point, iqm_low, iqm_high) = iqm_estimates(SCORES, reps=4000)["sdtw+"]
    assert point == pytest.approx(hand_iqm(SCORES["sdtw+"]))
    rng = np.random.default_rng(7)
    matrix = SCORES["sdtw+"]
    n_runs, n_tasks = matrix.shape
    idx = rng.integers(0, n_runs, (4000, n_runs, n_tasks))
    resampled = np.take_along_axis(matrix[None].repeat(4000, 0), idx, axis=1)
    iqms = scipy.stats.trim_mean(resampled.reshape(4000, -1), 0.25, axis=1)
    low, high = np.percentile(iqms, [2.5, 97.5])
    assert iqm_low == pytest.approx(low, abs=0.03) and iqm_high == pytest.approx(high, abs=0.03)
    single = iqm_estimates({"a": SCORES["ot"][:1]}, reps=100)["a"]
    assert single[0] == pytest.approx(hand_iqm(SCORES["ot"][:1])) and np.isnan(single[1:]).all()


def test_the_statistics_equal_rliables_bit_for_bit():
    """The report's IQM and P(X > Y) are rliable's (scipy's trim_mean, Mann-Whitney U) to the
    last bit, on scores with ties, equal columns and unequal run counts."""
    from rliable import metrics

    rng = np.random.default_rng(3)
    for trial in range(300):
        runs_x, runs_y, tasks = rng.integers(1, 9, 3)
        x = np.round(rng.random((runs_x, tasks)), int(trial % 3))  # 0-2 decimals: many ties
        y = np.round(rng.random((runs_y, tasks)), int(trial % 3))
        if trial % 10 == 0 and runs_x == runs_y:
            y[:, 0] = x[:, 0]  # an equal column: 0.5 by definition
        assert interquartile_mean(x) == metrics.aggregate_iqm(x)
        assert probability_of_improvement(x, y) == metrics.probability_of_improvement(x, y)
    with pytest.raises(ValueError, match="the same tasks"):
        probability_of_improvement(np.zeros((3, 2)), np.zeros((3, 4)))
    with pytest.raises(ValueError, match="must not hold NaN"):
        probability_of_improvement(np.full((2, 1), np.nan), np.zeros((2, 1)))


def test_the_intervals_are_rliables_resample_for_resample():
    """iqm_estimates and improvement_estimates give rliable's get_interval_estimates (its
    stratified and stratified-independent bootstraps, percentile method, the global stream
    seeded) to the last bit: the same draws in the same order, keys after keys, with rliable's
    own statistics. Mutations tried: the pair's indices drawn matrix by matrix instead of
    resample by resample, and a fresh stream per key: each fails here."""
    import warnings

    from rliable import library, metrics

    def rliable_intervals(score_dict, statistic, reps, seed):
        state = np.random.get_state()  # noqa: NPY002 (rliable draws from the global stream)
        np.random.seed(seed)  # noqa: NPY002
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FutureWarning)
                points, intervals = library.get_interval_estimates(
                    score_dict, statistic, reps=reps, random_state=np.random.RandomState(seed)
                )
        finally:
            np.random.set_state(state)  # noqa: NPY002
        return {k: (points[k][0], intervals[k][0, 0], intervals[k][1, 0]) for k in score_dict}

    rng = np.random.default_rng(11)
    for trial in range(4):  # rliable's own statistics take ~0.5 s per 100 resamples here
        runs_x, runs_y, tasks = rng.integers(2, 7, 3)
        x, y, z = (np.round(rng.random((r, tasks)), trial % 3) for r in (runs_x, runs_y, runs_y))
        reps, seed = 100 + trial, trial
        ours = iqm_estimates({"x": x, "z": z}, reps=reps, seed=seed)
        theirs = rliable_intervals(
            {"x": x, "z": z}, lambda m: np.array([metrics.aggregate_iqm(m)]), reps, seed
        )
        assert ours == theirs
        ours = improvement_estimates({"x": x, "y": y, "z": z}, "x", reps=reps, seed=seed)
        theirs = rliable_intervals(
            {"y": [x, y], "z": [x, z]},
            lambda a, b: np.array([metrics.probability_of_improvement(a, b)]),
            reps,
            seed,
        )
        assert ours == theirs


def test_bootstrap_ci_agrees_with_scipy_and_is_undefined_for_one_seed():
    # skewed scores: the percentile interval (ours) and the basic one differ by ~1.2 here
    values = np.random.default_rng(3).lognormal(0.0, 1.0, size=20)
    low, high = bootstrap_mean_ci(values, reps=20_000, seed=1)
    ref, basic = (
        scipy.stats.bootstrap(
            (values,), np.mean, n_resamples=20_000, method=method, random_state=2
        ).confidence_interval
        for method in ("percentile", "basic")
    )
    assert low == pytest.approx(ref.low, abs=0.1) and high == pytest.approx(ref.high, abs=0.1)
    assert abs(low - basic.low) > 0.5 and abs(high - basic.high) > 0.5  # the test can tell
    assert all(np.isnan(bootstrap_mean_ci([0.7])))
    assert bootstrap_mean_ci([0.5, 0.5, 0.5]) == (0.5, 0.5)


def test_cluster_bootstrap_resamples_whole_groups():
    rng = np.random.default_rng(4)
    # one group per value: the ordinary bootstrap, draw for draw
    values = rng.uniform(size=25)
    ungrouped = bootstrap_mean_ci(values, reps=3000, seed=5)
    assert bootstrap_mean_ci(values, reps=3000, seed=5, groups=np.arange(25)) == (
        pytest.approx(ungrouped)
    )
    # 40 rollouts of 10 frames, each frame its rollout's level plus a little noise: the CI is
    # the one of the 40 rollout means (scipy), not the ~sqrt(10)x narrower one of 400 frames
    levels = rng.normal(size=40)
    frames = np.repeat(levels, 10) + rng.normal(scale=0.01, size=400)
    groups = np.repeat(rng.permutation(40) * 7, 10)  # ids need not be 0..n-1
    low, high = bootstrap_mean_ci(frames, reps=20_000, seed=1, groups=groups)
    ref = scipy.stats.bootstrap(
        (frames.reshape(40, 10).mean(axis=1),),
        np.mean,
        n_resamples=20_000,
        method="percentile",
        random_state=2,
    ).confidence_interval
    assert low == pytest.approx(ref.low, abs=0.03) and high == pytest.approx(ref.high, abs=0.03)
    naive_low, naive_high = bootstrap_mean_ci(frames, reps=20_000, seed=1)
    assert (high - low) / (naive_high - naive_low) == pytest.approx(np.sqrt(10), rel=0.2)
    # unequal groups: a resample's mean is over its frames, so a big group weighs more
    # (two groups: a resample holds both with p = 1/2, and then its mean is 1/10, not 1/2)
    middle = bootstrap_mean_ci([0.0] * 9 + [1.0], 4000, 0.4, seed=0, groups=[0] * 9 + [1])
    assert middle == (pytest.approx(0.1), pytest.approx(0.1))
    assert all(np.isnan(bootstrap_mean_ci([0.2, 0.4], groups=[3, 3])))  # one group
    with pytest.raises(ValueError, match="groups must give one group per value"):
        bootstrap_mean_ci([0.2, 0.4], groups=[1])


def test_a_run_faster_than_the_clock_is_read_and_an_old_record_gets_its_speed(tmp_path):
    """A run whose wall time rounds to 0 s (a toy env on an idle machine) is read; its speed is
    its own recorded one. Before the fix, the fallback ``steps / wall`` was evaluated even when
    the summary had the speed, and the report died on a ZeroDivisionError."""
    fast = tmp_path / "runs" / "left-arm-out" / "ot" / "sac-seed0"
    fake_run(fast, HumanoidConfig(task="left-arm-out", reward="ot", seed=0, steps=4000), 0.5)
    old = tmp_path / "runs" / "left-arm-out" / "ot" / "sac-seed1"
    fake_run(old, HumanoidConfig(task="left-arm-out", reward="ot", seed=1, steps=4000), 0.5)
    for path, wall, speed in ((fast, 0.0, 1e4), (old, 8.0, None)):
        summary = json.loads((path / "summary.json").read_text())
        summary["wall_seconds"] = wall
        summary.pop("steps_per_second")
        if speed is not None:
            summary["steps_per_second"] = speed
        (path / "summary.json").write_text(json.dumps(summary))
    runs = sorted(discover_runs(tmp_path)[0], key=lambda r: r.seed)
    assert [r.steps_per_second for r in runs] == [1e4, 4000 / 8.0]


def test_a_truncated_or_incomplete_summary_is_named_not_a_bare_traceback(tmp_path, capsys):
    """``seqreward report`` on a run whose summary.json a killed process cut short, or one
    without its final_success, stops with one line naming that file (before: a bare
    JSONDecodeError, a KeyError). Mutations tried: read_run reading summary.json with
    json.loads again; records' require_keys call dropped: each fails here."""
    from seqreward.cli import main

    humanoid_tree(tmp_path, seeds=[0])
    summary = tmp_path / "runs" / "left-arm-out" / "ot" / "sac-seed0" / "summary.json"
    whole = json.loads(summary.read_text())
    incomplete = {k: v for k, v in whole.items() if k != "final_success"}
    for text, message in (
        (json.dumps(whole)[:40], "not valid JSON ("),  # cut short by a killed write
        (json.dumps(incomplete), "no 'final_success' key"),
    ):
        summary.write_text(text)
        assert main(["report", str(tmp_path), "--reps", "100"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"seqreward: error: {summary}: {message}"), err
        assert err.endswith("; delete it or rerun the run.\n") and err.count("\n") == 1
    summary.write_text(json.dumps(whole))
    assert len(discover_runs(tmp_path)[0]) == 6  # the sound record: read


def test_curve_band_interpolates_onto_shared_steps():
    a = (np.array([100, 200, 300]), np.array([0.0, 0.5, 1.0]))
    b = (np.array([150, 300, 450]), np.array([0.0, 1.0, 1.0]))
    steps, mean, low, high = curve_band([a, b], reps=500)
    np.testing.assert_array_equal(steps, [100, 150, 200, 300])  # up to the shorter run's end
    expected = (np.interp(steps, *a) + np.interp(steps, *b)) / 2
    np.testing.assert_allclose(mean, expected)
    assert np.all(low <= mean + 1e-12) and np.all(mean <= high + 1e-12)
    _, _, low1, high1 = curve_band([a])
    assert np.isnan(low1).all() and np.isnan(high1).all()


def test_one_seed_half_done_sweep_and_mixed_settings(tmp_path):
    """One seed (no CI), runs missing from the sweep, an unfinished run, two CrossQ widths."""
    humanoid_tree(tmp_path, seeds=[0])
    shutil.rmtree(tmp_path / "runs" / "left-arm-up" / "ot")  # a task one method lacks
    unfinished = tmp_path / "runs" / "left-arm-up" / "ot" / "sac-seed0"
    unfinished.mkdir(parents=True)
    config = HumanoidConfig(task="left-arm-up", reward="ot", seed=0, steps=4000)
    (unfinished / "config.json").write_text(json.dumps({"config": dataclasses.asdict(config)}))
    sweep = {"env": "humanoid", "tasks": TASKS, "rewards": ["sdtw+", "ot"]}
    sweep |= {"seeds": [0, 1], "steps": 4000, "algo": ["sac"]}
    (tmp_path / "sweep.json").write_text(json.dumps(sweep))
    for width in (256, 1024):
        config = HumanoidConfig(
            task="left-arm-out", reward="sdtw+", algo="crossq", crossq_critic_width=width
        )
        fake_run(tmp_path / "other" / f"crossq{width}", config, 0.5)

    records, started = discover_runs(tmp_path)
    assert started == [unfinished]
    settings = {r.setting for r in records}
    assert settings == {
        "sac",
        "crossq (crossq_critic_width=256)",
        "crossq (crossq_critic_width=1024)",
    }
    write_report(tmp_path, reps=200)
    md = (tmp_path / "report.md").read_text()
    assert "n/a (1 seed)" in md and "n/a (1 seed per task)" in md
    assert "of the 12 its sweep.json asks for" in md
    assert "runs/left-arm-up/ot/sac-seed0" in md and "runs/both-arms-out/ot/sac-seed1" in md
    assert "tasks without a run of every method left out: left-arm-up" in md
    aggregate = {
        (r["setting"], r["method"]): r
        for r in read_csv(tmp_path / "aggregate.csv", "final_success")
    }
    sac = aggregate[("sac", "sdtw+")]
    assert sac["tasks"] == "2" and sac["iqm_low"] == ""  # undefined CI, not a crash
    kept = SCORES["sdtw+"][:1, :2]
    assert float(sac["iqm"]) == pytest.approx(hand_iqm(kept), abs=1e-4)


def test_a_run_short_of_its_sweeps_budget_is_unfinished_not_pooled(tmp_path):
    """A sweep whose budget was raised to 8000 steps after its runs trained 4000: the report
    pools none of the short runs with the finished ones. One run continued to 8000 is the only
    record; every other run is listed as not finished."""
    humanoid_tree(tmp_path, seeds=[0, 1])
    sweep = {"env": "humanoid", "tasks": TASKS, "rewards": ["sdtw+", "ot"]}
    sweep |= {"seeds": [0, 1], "steps": 8000, "algo": ["sac"]}
    (tmp_path / "sweep.json").write_text(json.dumps(sweep))
    continued = tmp_path / "runs" / TASKS[0] / "sdtw+" / "sac-seed0"
    shutil.rmtree(continued)
    config = HumanoidConfig(task=TASKS[0], reward="sdtw+", seed=0, steps=8000)
    fake_run(continued, config, 0.9, steps=8000)
    write_report(tmp_path, reps=200)
    [row] = read_csv(tmp_path / "summary.csv")
    assert (row["task"], row["seed"], row["steps"]) == (TASKS[0], "0", "8000")
    md = (tmp_path / "report.md").read_text()
    assert f"runs/{TASKS[1]}/ot/sac-seed1" in md.split("Not finished yet")[1]
    shutil.rmtree(continued)  # every run short: nothing to report, and the fix said
    from seqreward.errors import UsageError

    with pytest.raises(UsageError, match=r"no run under .* has reached the steps"):
        write_report(tmp_path, reps=200)


def test_a_started_run_is_listed_once_from_a_relative_root(tmp_path, monkeypatch):
    """An expected run that has started (config.json, no summary) is both missing and
    unfinished; from a relative report root (as budget-sync.sh calls it) it is listed once."""
    humanoid_tree(tmp_path / "sweep", seeds=[0])
    sweep = {"env": "humanoid", "tasks": TASKS, "rewards": ["sdtw+", "ot"]}
    sweep |= {"seeds": [0, 1], "steps": 4000, "algo": ["sac"]}
    (tmp_path / "sweep" / "sweep.json").write_text(json.dumps(sweep))
    started = tmp_path / "sweep" / "runs" / TASKS[0] / "ot" / "sac-seed1"
    started.mkdir(parents=True)
    config = HumanoidConfig(task=TASKS[0], reward="ot", seed=1, steps=4000)
    (started / "config.json").write_text(json.dumps({"config": dataclasses.asdict(config)}))
    monkeypatch.chdir(tmp_path)
    write_report(Path("sweep"), reps=200)
    listed = (tmp_path / "sweep" / "report.md").read_text().split("Not finished yet")[1]
    assert listed.count(f"runs/{TASKS[0]}/ot/sac-seed1") == 1
    assert " and 0 more" not in listed and listed.count("sac-seed1") == len(TASKS) * 2


def test_a_field_tuned_per_reward_is_part_of_the_method_not_a_setting(tmp_path):
    """A sweep's per_reward field (each reward's tuned temperature) leaves one setting whose
    statistics are those of the same runs with the field equal, and the report names it; the
    same runs without the declaration split into one setting per value."""
    sweep = {"env": "humanoid", "tasks": TASKS, "rewards": ["sdtw+", "ot"], "seeds": [0, 1, 2]}
    sweep |= {"steps": 4000, "algo": ["sac"]}
    scale = {"sdtw+": 0.3, "ot": 0.03}
    for root, scales in (("tuned", scale), ("plain", {"sdtw+": 0.1, "ot": 0.1})):
        for method, scores in SCORES.items():
            for j, task in enumerate(TASKS):
                for i in range(3):
                    config = HumanoidConfig(
                        task=task, reward=method, seed=i, steps=4000, reward_scale=scales[method]
                    )
                    run = tmp_path / root / "runs" / task / method / f"sac-seed{i}"
                    fake_run(run, config, float(scores[i, j]))
    per_reward = {m: {"reward_scale": s} for m, s in scale.items()}
    (tmp_path / "tuned" / "sweep.json").write_text(json.dumps({**sweep, "per_reward": per_reward}))
    (tmp_path / "plain" / "sweep.json").write_text(json.dumps(sweep))
    for root in ("tuned", "plain"):
        write_report(tmp_path / root, reps=300)
    for name in ("per_task.csv", "aggregate.csv"):
        tuned, plain = (read_csv(tmp_path / root / name) for root in ("tuned", "plain"))
        assert tuned == plain and len(tuned) > 0
    md = (tmp_path / "tuned" / "report.md").read_text()
    assert "Set per method (the sweep's per_reward): reward_scale: ot 0.03, sdtw+ 0.3." in md
    # undeclared, the same field is a setting of its own (the seeds no longer pool)
    (tmp_path / "tuned" / "sweep.json").write_text(json.dumps(sweep))
    records, _ = discover_runs(tmp_path / "tuned")
    assert {r.setting for r in records} == {"sac (reward_scale=0.3)", "sac (reward_scale=0.03)"}
    # declared, but one reward's runs disagree on it: they do not pool either
    (tmp_path / "tuned" / "sweep.json").write_text(json.dumps({**sweep, "per_reward": per_reward}))
    odd = tmp_path / "tuned" / "runs" / TASKS[0] / "ot" / "sac-seed0" / "config.json"
    record = json.loads(odd.read_text())
    record["config"]["reward_scale"] = 0.1
    odd.write_text(json.dumps(record))
    records, _ = discover_runs(tmp_path / "tuned")
    assert len({r.setting for r in records}) == 3


def test_nav_runs_get_the_trajectory_figure(tmp_path):
    for demo in ("constant-pace", "variable-pace"):
        for method in ("sdtw+", "ot"):
            for seed in (9, 1):
                config = NavConfig(demo=demo, reward=method, seed=seed, steps=640)
                run = tmp_path / "runs" / demo / method / f"seed{seed}"
                fake_run(run, config, 0.5, steps=640)
                summary = json.loads((run / "summary.json").read_text())
                summary |= {"demo": demo, "final_cells": "0,0 0,1 0,2 0,3 1,4 2,4 2,3 2,3"}
                (run / "summary.json").write_text(json.dumps(summary))
    write_report(tmp_path, reps=200)
    rows = read_csv(tmp_path / "summary.csv")
    assert {r["algo"] for r in rows} == {"ppo"} and {r["env"] for r in rows} == {"nav"}
    assert (tmp_path / "report_figures" / "trajectories_ppo.png").stat().st_size > 5_000
    assert "Final trajectories, seed 9" in (tmp_path / "report.md").read_text()


CHROMIUM = Path("/usr/bin/chromium")
CHECK_IMAGES = """<script>
window.addEventListener("load", function () {
  var images = Array.from(document.images);
  var broken = images.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var mark = document.createElement("div");
  mark.id = "image-check";
  mark.textContent = "IMAGES " + images.length + " BROKEN " + broken.length;
  document.body.appendChild(mark);
});
</script>"""


def test_html_report_renders_in_headless_chromium(tmp_path):
    if not CHROMIUM.is_file():
        why = "no /usr/bin/chromium (apt-get install chromium); HTML not rendered"
        if os.environ.get("SEQREWARD_REQUIRE_CHROMIUM") == "1":  # .ci/run sets it: fail there
            pytest.fail(why)
        pytest.skip(why)
    humanoid_tree(tmp_path, seeds=range(2), gif=True)
    write_report(tmp_path, reps=200)
    page = (tmp_path / "report.html").read_text()
    assert 'src="report_figures' not in page and "file://" not in page  # self-contained
    n_png, n_gif = page.count("data:image/png;base64,"), page.count("data:image/gif;base64,")
    figures = sorted(p.name for p in (tmp_path / "report_figures").glob("*.png"))
    # the aggregate figure for the final and the last-3 success (from metrics.csv), the curves
    assert figures == ["aggregate_sac.png", "aggregate_sac_last3_success.png", "curves_sac.png"]
    assert n_png == len(figures) and n_gif == 6  # one rollout per (task, method)
    probe = tmp_path / "probe" / "report.html"  # a copy elsewhere: nothing relative to load
    short = Path(tempfile.mkdtemp(prefix="chr-"))  # in the session's own temp dir
    probe.parent.mkdir()
    probe.write_text(page.replace("</body>", CHECK_IMAGES + "</body>"))
    result = subprocess.run(
        [
            str(CHROMIUM),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={tmp_path / 'chromium-profile'}",
            "--virtual-time-budget=5000",
            "--dump-dom",
            probe.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "TMPDIR": str(short)},  # its socket dir, a short path (<108 bytes)
    )
    shutil.rmtree(short, ignore_errors=True)
    assert f"IMAGES {n_png + n_gif} BROKEN 0" in result.stdout, result.stderr[-2000:]


def test_report_cli(tmp_path):
    humanoid_tree(tmp_path, seeds=[0, 1])
    run = [sys.executable, "-m", "seqreward.cli", "report"]
    result = subprocess.run(
        [*run, str(tmp_path), "--reps", "100"], capture_output=True, text=True, check=True
    )
    assert "report.html" in result.stdout and (tmp_path / "report.html").is_file()
    missing = subprocess.run([*run, str(tmp_path / "nothing")], capture_output=True, text=True)
    assert missing.returncode == 2 and "does not exist" in missing.stderr


def test_score_axes_fit_counts_and_keep_the_unit_range_for_fractions(tmp_path, monkeypatch):
    """Meta-World's success steps (0-63) must not be clipped to a success fraction's [0, 1]."""
    from seqreward.experiments import plots

    limits = []

    def capture(path, figure, **kwargs):
        axis = figure.axes[0]
        limits.append(axis.get_ylim() if axis.get_ylabel() else axis.get_xlim())
        return Path(path)

    monkeypatch.setattr(plots, "save_figure", capture)
    steps = np.array([10.0, 20.0, 30.0])
    nan = np.full(3, np.nan)
    counts = {"t": {"orca": (steps, np.array([0.0, 17.4, 26.0]), nan, nan)}}
    fractions = {"t": {"orca": (steps, np.array([0.0, 0.5, 1.0]), nan, nan)}}
    plots.plot_success_bands(counts, tmp_path / "a.png", ylabel="success steps")
    plots.plot_success_bands(fractions, tmp_path / "b.png", ylabel="ordered success")
    plots.plot_intervals({"IQM": {"orca": (25.0, 20.0, 31.0)}}, tmp_path / "c.png")
    plots.plot_intervals({"IQM": {"orca": (0.4, 0.2, 0.6)}}, tmp_path / "d.png")
    (a, b, c, d) = limits
    assert a[0] < 0 and 26.0 < a[1] < 28.0 and b == pytest.approx((-0.05, 1.05))
    assert c[0] < 0 and 31.0 < c[1] < 32.0 and d == pytest.approx((-0.02, 1.02))


def test_each_env_names_the_shared_scores_in_its_own_report(tmp_path):
    """Meta-World's "success" is a success at some step, not the humanoid's ordered success:
    its report says so, and the humanoid's report keeps its name."""
    from seqreward.envs.metaworld.run import MetaWorldConfig
    from seqreward.experiments.report import score_table

    humanoid_tree(tmp_path / "humanoid", seeds=range(2))
    for seed in range(2):
        config = MetaWorldConfig(task="button-press", reward="orca", seed=seed, steps=4000)
        run = tmp_path / "mw" / "runs" / f"orca-seed{seed}"
        fake_run(run, config, 0.5)
        record = json.loads((run / "config.json").read_text())
        (run / "config.json").write_text(json.dumps({**record, "env": "metaworld"}))
    write_report(tmp_path / "humanoid", reps=50)
    write_report(tmp_path / "mw", reps=50)
    humanoid = (tmp_path / "humanoid" / "report.md").read_text()
    metaworld = (tmp_path / "mw" / "report.md").read_text()
    assert "success: ordered success (final evaluation)" in humanoid
    assert "success: episodes with a success at some step (final)" in metaworld
    assert "ordered success" not in metaworld
    # the floor is the humanoid's: a column and a legend there, neither for Meta-World
    assert "| floor | steps |" in humanoid and "Floor: the still-standing floor." in humanoid
    assert "floor" not in metaworld.lower()
    assert "floor" not in (tmp_path / "mw" / "per_task.csv").read_text().splitlines()[0]
    assert "floor" in (tmp_path / "humanoid" / "per_task.csv").read_text().splitlines()[0]
    # no env's words for the shared scores: the generic ones
    assert score_table()["final_success"][1] == "success (final evaluation)"
    assert score_table("humanoid")["final_success"][1] == "ordered success (final evaluation)"


def test_curve_band_is_the_bootstrap_over_seeds_exactly_enumerated():
    """The band against the exact bootstrap distribution. Two seeds: a resample is (a, a),
    (a, b) or (b, b) with probabilities 1/4, 1/2, 1/4, so the 95% band is [min, max] of the
    two interpolated curves at every step. Four seeds: all 4^4 equally likely resamples
    enumerated; at each step low and high are the 2.5% and 97.5% quantiles of their means
    (within 1% of probability), and a 50% band lies inside. Mutations tried: percentiles of
    the seeds' values instead of the resampled means; the tail 1 - confidence (not halved);
    resampling with the seed index drawn from len - 1: each fails here."""
    a = (np.array([100, 200, 300]), np.array([0.0, 0.5, 1.0]))
    b = (np.array([150, 300, 450]), np.array([0.2, 0.1, 0.4]))
    steps, _, low, high = curve_band([a, b], reps=2000, seed=3)
    both = np.stack([np.interp(steps, *a), np.interp(steps, *b)])
    np.testing.assert_allclose(low, both.min(axis=0))
    np.testing.assert_allclose(high, both.max(axis=0))

    rng = np.random.default_rng(5)
    curves = [(np.array([0, 10, 20]), rng.random(3)) for _ in range(4)]
    steps, _, low, high = curve_band(curves, reps=20_000, seed=1)
    values = np.stack([v for _, v in curves])  # (4, 3): the steps are shared
    every = np.array(list(itertools.product(range(4), repeat=4)))  # (256, 4)
    exact = values[every].mean(axis=1)  # (256, 3): each resample's mean at each step
    for k in range(3):
        below, at_most = (
            (exact[:, k] < low[k] - 1e-12).mean(),
            (exact[:, k] <= low[k] + 1e-12).mean(),
        )
        assert below <= 0.035 and at_most >= 0.015, (k, below, at_most)
        above, at_least = (
            (exact[:, k] > high[k] + 1e-12).mean(),
            (exact[:, k] >= high[k] - 1e-12).mean(),
        )
        assert above <= 0.035 and at_least >= 0.015, (k, above, at_least)
    _, _, low50, high50 = curve_band(curves, reps=20_000, confidence=0.5, seed=1)
    assert np.all(low < low50) and np.all(high50 < high)


def test_the_report_states_each_runs_updates_counted_or_for_an_older_record_its_configs(tmp_path):
    """A summary's ``updates`` is reported as it is; a record before the count (no ``updates``,
    ``gradient_steps`` 120 per rollout of 8 x 120 steps in its config) gets what its config
    made: 120 updates after each rollout (960 steps) that ends past learning_starts 5,000; of
    the ten rollouts of 9,600 steps those ending at 5,760 .. 9,600, five: 600 updates."""
    from seqreward.envs.humanoid.run import HumanoidConfig
    from seqreward.experiments.report import discover_runs

    new, old = tmp_path / "runs" / "new", tmp_path / "runs" / "old"
    fake_run(new, HumanoidConfig(task="left-arm-out", reward="ot", seed=0, steps=9600), 0.5, 9600)
    summary = json.loads((new / "summary.json").read_text())
    (new / "summary.json").write_text(json.dumps({**summary, "updates": 1234}))
    fake_run(old, HumanoidConfig(task="left-arm-out", reward="ot", seed=1, steps=9600), 0.5, 9600)
    record = json.loads((old / "config.json").read_text())
    record["config"].pop("updates_per_step")
    record["config"]["gradient_steps"] = 120
    (old / "config.json").write_text(json.dumps(record))
    records, _ = discover_runs(tmp_path)
    assert {r.path.name: r.updates for r in records} == {"new": 1234, "old": 600}


def test_a_score_declared_lower_is_better_is_reported_and_compared_that_way(tmp_path):
    """A user's env that declares a final distance (lower is better) and no ReportSpec.scores:
    its summary's best_ is the minimum, and the report analyses the score with P(reference
    better) counting the lower distance as better (sdtw+'s distances 0.1 against ot's 0.9 on
    every seed: P = 1)."""
    from dataclasses import dataclass

    from seqreward.experiments.report import declared_scores, write_report
    from seqreward.registry import EnvSpec, register, unregister
    from seqreward.training.schedule import score_summary
    from toy_env import ToyConfig, ToyRun

    rows = [{"distance": 0.5}, {"distance": 0.2}, {"distance": 0.3}]
    assert score_summary(rows, ["distance"], ["distance"])["best_distance"] == 0.2
    assert score_summary(rows, ["distance"])["best_distance"] == 0.5

    @dataclass
    class DistanceConfig(ToyConfig):
        algo: str = "ppo"

    class DistanceRun(ToyRun):
        metric_fields = ("step", "success", "distance")
        summary_scores = ("success", "distance")
        lower_is_better = ("distance",)

    register(
        EnvSpec(name="toy-distance", summary="", config_class=DistanceConfig, run_class=DistanceRun)
    )
    try:
        assert declared_scores("toy-distance")["final_distance"][0] == "distance (lower is better)"
        for reward, distance in (("sdtw+", 0.1), ("ot", 0.9)):
            for seed in range(3):
                for task in ("walk", "back"):
                    run = tmp_path / "runs" / task / reward / f"seed{seed}"
                    config = DistanceConfig(task=task, reward=reward, seed=seed)
                    fake_run(run, config, 0.5)
                    record = {"env": "toy-distance", "config": dataclasses.asdict(config)}
                    (run / "config.json").write_text(json.dumps(record))
                    summary = json.loads((run / "summary.json").read_text())
                    summary["final_distance"] = distance + 0.01 * seed
                    (run / "summary.json").write_text(json.dumps(summary))
        write_report(tmp_path, reps=200)
        rows = list(csv.DictReader((tmp_path / "aggregate.csv").open()))
        (ot,) = [r for r in rows if r["score"] == "final_distance" and r["method"] == "ot"]
        assert float(ot["p_sdtw+_better"]) == 1.0
    finally:
        unregister("toy-distance")
