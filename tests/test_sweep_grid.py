"""Sweep grids (``grid:`` in a sweep file) and failed runs (``failed.txt``), held against
hand-built expectations: every crossed point its own run directory and config, dict values as
the tuning files use them, colliding directory names refused with the cause named, and a
failed run's record through ``seqreward sweep``, a rerun and ``seqreward report``."""

import csv
import itertools
import json

import pytest

import toy_env  # registers the "toy" env
from seqreward.cli import main
from seqreward.experiments.sweep import FAILED_FILE, execute_run, plan_sweep, sweep_from_mapping

TOY = {"env": "toy", "tasks": ["walk"], "rewards": ["sdtw+", "ot"], "seeds": [0, 1], "steps": 64}
METAWORLD = {"env": "metaworld", "tasks": ["button-press"], "rewards": ["sdtw+"], "seeds": [0]}
METAWORLD["steps"] = 1008


def test_two_grid_keys_are_crossed_each_point_its_own_config_and_directory(tmp_path):
    """Mutations tried: the grid points from zip instead of itertools.product (4 runs, not
    8); the directory suffix naming only the first key: each fails here."""
    grid = {"n_envs": [1, 2], "episode_length": [4, 8]}
    plan = plan_sweep(sweep_from_mapping({**TOY, "grid": grid}), tmp_path)
    expected = [  # seeds outermost, then tasks, rewards, and the grid in its keys' order
        (seed, reward, n, length)
        for seed, reward, (n, length) in itertools.product(
            [0, 1], ["sdtw+", "ot"], [(1, 4), (1, 8), (2, 4), (2, 8)]
        )
    ]
    got = [(r.seed, r.reward, r.config.n_envs, r.config.episode_length) for r, _ in plan]
    assert got == expected
    names = [r.path.relative_to(tmp_path).as_posix() for r, _ in plan]
    assert len(set(names)) == len(expected) == 16
    assert names[-2] == "runs/walk/ot/seed1-n_envs_2-episode_length_4"


def test_dict_grid_values_reach_each_config_unshared_and_round_trip(tmp_path):
    """reward_options as the tuning files cross it: each run gets its own copy of its dict
    (mutation tried: the deepcopy of the grid point dropped, so runs share one dict: fails
    here), the directory names the dict's entries, and sweep.json reads back the same grid."""
    options = [{"gamma": 1.0}, {"gamma": 0.1, "bonus": "none"}]
    data = {**METAWORLD, "grid": {"reward_options": options, "tau_reward": [0.1, 0.3]}}
    sweep = sweep_from_mapping(data)
    plan = plan_sweep(sweep, tmp_path)
    got = [(r.config.reward_options, r.config.tau_reward) for r, _ in plan]
    assert got == [(o, t) for o in options for t in (0.1, 0.3)]
    plan[0][0].config.reward_options["gamma"] = 5.0  # one run's dict changed ...
    assert plan[1][0].config.reward_options == {"gamma": 1.0}  # ... not the next run's
    assert options[0] == {"gamma": 1.0}  # nor the sweep's
    names = [r.path.name for r, _ in plan]
    assert names[2] == "crossq-seed0-reward_options_gamma_0.1_bonus_none_-tau_reward_0.1"
    assert sweep_from_mapping(json.loads(json.dumps(sweep.to_dict()))) == sweep


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ({"reward_options": [{"a b": 1}, {"a_b": 1}]}, "reward_options={'a b': 1} and"),
        ({"tau_reward": [0.1, 0.1]}, "tau_reward=0.1 and tau_reward=0.1"),
    ],
)
def test_grid_points_with_one_directory_name_are_refused_naming_the_points(tmp_path, grid, message):
    """Two grid values whose slugs collide (or a value listed twice) would train into one
    directory: refused before anything starts, naming the two points. The old message blamed
    the tasks ("two tasks share a run directory name (button-press); rename one of them"),
    with one task in the sweep: a real bug, fixed with this test."""
    with pytest.raises(ValueError, match="two grid points share a run directory name") as error:
        plan_sweep(sweep_from_mapping({**METAWORLD, "grid": grid}), tmp_path)
    assert message in str(error.value)


def test_tasks_with_one_directory_name_are_refused_naming_both(tmp_path, monkeypatch):
    monkeypatch.setitem(toy_env.TASKS, "walk back", toy_env.TASKS["walk"])
    monkeypatch.setitem(toy_env.TASKS, "walk_back", toy_env.TASKS["walk"])
    data = {**TOY, "tasks": ["walk back", "walk_back"]}
    with pytest.raises(ValueError, match="'walk back' and 'walk_back', both walk_back"):
        plan_sweep(sweep_from_mapping(data), tmp_path)


def test_a_grid_value_reaches_the_trained_runs_config_and_its_training(tmp_path):
    """Each planned run trained as a sweep worker trains it (execute_run, in this process):
    its config.json holds its grid value, and it trained with it (episode_length 4 or 8 with
    2 envs: PPO's rollout is one episode per env, n_steps = the value; evaluations at 32 and
    64 steps). Mutation tried: the grid point left out of the config's fields (every run the
    default 8): fails here."""
    from stable_baselines3 import PPO

    data = {**TOY, "rewards": ["ot"], "seeds": [0], "eval_every": 32, "checkpoint_every": 32}
    plan = plan_sweep(sweep_from_mapping({**data, "grid": {"episode_length": [4, 8]}}), tmp_path)
    for (run, status), length in zip(plan, (4, 8), strict=True):
        assert status == "new" and run.path.name == f"seed0-episode_length_{length}"
        assert execute_run(run)["steps"] == 64
        record = json.loads((run.path / "config.json").read_text())
        assert record["config"]["episode_length"] == length
        assert PPO.load(run.path / "model.zip", device="cpu").n_steps == length
        rows = list(csv.DictReader((run.path / "metrics.csv").open()))
        assert [r["step"] for r in rows] == ["32", "64"]


@pytest.mark.slow
def test_failed_runs_through_the_sweep_command_a_rerun_and_the_report(tmp_path, capsys):
    """``seqreward sweep`` with a run that fails in setup (broken) and one that fails after
    its first checkpoint (fail-once, once): exit status 1, every failure named with its error,
    each in its directory's failed.txt. The same command again: the broken run's failed.txt
    holds its new error alone (overwritten, not appended), fail-once resumes from its
    checkpoint (its first evaluation row kept byte for byte, wall time included) to the
    metrics of an uninterrupted run and loses its failed.txt. ``seqreward report`` then
    reports the two finished runs and names the failed one as not finished. Mutations tried:
    failed.txt opened for appending; its removal after a finished rerun dropped; run_status
    ignoring checkpoints (fail-once retrained from scratch); the command's exit status 0 on a
    failed sweep; the report not listing runs sweep.json asks for: each fails here."""
    from toy_env import ToyConfig, ToyRun

    data = {**TOY, "tasks": ["walk", "broken", "fail-once"], "rewards": ["ot"], "seeds": [0]}
    data.update(steps=128, eval_every=64, checkpoint_every=64)
    (tmp_path / "sweep.yaml").write_text(json.dumps(data))
    out = tmp_path / "sweep"
    # one worker (this process): each failure is recorded and the next run trains
    argv = ["sweep", str(tmp_path / "sweep.yaml"), "--out", str(out), "--workers", "1"]
    runs = {task: out / "runs" / task / "ot" / "seed0" for task in data["tasks"]}
    broken = "RuntimeError: the broken task's run fails"
    once = "RuntimeError: the fail-once task's run fails after its first checkpoint"

    assert main([*argv, "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "seqreward: error: 2 of 3 runs failed:" in err
    assert f"{runs['broken']}: {broken}" in err and f"{runs['fail-once']}: {once}" in err
    assert "Fix the cause and rerun the same command" in err
    for task, error in (("broken", broken), ("fail-once", once)):  # each its whole traceback
        text = (runs[task] / FAILED_FILE).read_text()
        assert text.startswith("Traceback (most recent call last):\n")
        assert text.endswith(error + "\n")
    assert (runs["fail-once"] / "failed-once").read_text() == "64"  # after its checkpoint
    first_row = (runs["fail-once"] / "metrics.csv").read_text().splitlines()[1]
    assert not (runs["walk"] / FAILED_FILE).exists()

    assert main([*argv, "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "1 of 3 runs failed:" in err and "fail-once" not in err
    text = (runs["broken"] / FAILED_FILE).read_text()  # one error, the new one
    assert text.count("Traceback (most recent call last)") == 1 and text.endswith(broken + "\n")
    assert not (runs["fail-once"] / FAILED_FILE).exists()
    lines = (runs["fail-once"] / "metrics.csv").read_text().splitlines()
    assert lines[1] == first_row  # kept from the checkpoint, not trained again
    whole = tmp_path / "whole"
    whole.mkdir()
    (whole / "failed-once").write_text("")  # this one is not to fail
    ToyRun(ToyConfig(task="fail-once", reward="ot", steps=128), whole, progress=False).run()
    assert [line.rsplit(",", 2)[0] for line in lines] == [
        line.rsplit(",", 2)[0] for line in (whole / "metrics.csv").read_text().splitlines()
    ]

    assert main(["report", str(out)]) == 0
    with (out / "summary.csv").open() as handle:
        assert sorted(r["task"] for r in csv.DictReader(handle)) == ["fail-once", "walk"]
    report = (out / "report.md").read_text()
    assert "2 finished run(s)" in report and "of the 3 its sweep.json asks for" in report
    assert "Not finished yet (left out below): runs/broken/ot/seed0." in report
