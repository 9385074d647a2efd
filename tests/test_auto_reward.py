"""``--reward auto``: a run diagnoses its own demo, trains the recommended reward at the
recommended temperature, and keeps the diagnosis and the choice in its run directory."""

import csv
import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def trained_best(env: str, task: str) -> set[str]:
    """The methods whose cells trained best on ``task`` in the committed validation (the
    outcomes of this project's own runs, not the diagnosis)."""
    with open(REPO / "docs" / "diagnosis" / "validation.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["env"] == env and r["task"] == task]
    best = max(float(r["outcome"]) for r in rows)
    return {r["method"] for r in rows if float(r["outcome"]) == best}


def test_auto_on_nav_variable_pace_trains_what_the_committed_validation_says_trains_best(
    tmp_path, capsys
):
    from seqreward.cli import main

    out = tmp_path / "run"
    command = ["train", "nav", "--demo", "variable-pace", "--reward", "auto", "--steps", "256"]
    assert main([*command, "--out", str(out), "--no-progress"]) in (0, None)
    printed = capsys.readouterr()
    choice = json.loads((out / "diagnosis" / "choice.json").read_text())
    assert choice["reward"] in trained_best("nav", "variable-pace")
    config = json.loads((out / "config.json").read_text())["config"]
    assert config["reward"] == choice["reward"] and config["reward_options"] == choice["options"]
    assert json.loads((out / "summary.json").read_text())["reward"] == choice["reward"]
    for name in ("summary.csv", "diagnosis.csv", "diagnosis.png"):
        assert (out / "diagnosis" / name).is_file(), name
    with open(out / "diagnosis" / "summary.csv") as f:
        recommended = [r for r in csv.DictReader(f) if r["recommended"] == "True"]
    assert [r["method"] for r in recommended] == [choice["reward"]]
    assert "--reward auto:" in printed.err  # the choice is said
    assert "--reward auto: recommendation: " in printed.err  # with the diagnosis's evidence
    assert choice["warnings"] == []  # nav's demo moves at every step: nothing to warn about


def test_a_resumed_auto_run_keeps_its_choice_and_an_env_without_a_diagnosis_refuses(tmp_path):
    from seqreward.envs.nav import NavConfig, NavRun
    from seqreward.errors import UsageError
    from seqreward.registry import get_env
    from seqreward.training.auto_reward import chosen_reward
    from toy_env import ToyConfig

    out = tmp_path / "run"
    out.mkdir()
    saved = {"reward": "sdtw", "reward_options": {"gamma": 0.5}}
    (out / "config.json").write_text(json.dumps({"config": saved}))
    run = NavRun(NavConfig(demo="variable-pace", reward="auto", steps=64), out, progress=False)
    resumed = chosen_reward(run, resume=True)
    assert (resumed.reward, resumed.reward_options) == ("sdtw", {"gamma": 0.5})
    toy = get_env("toy").run_class(ToyConfig(task="walk", reward="sdtw+"), tmp_path / "toy")
    with pytest.raises(UsageError, match="--reward auto needs the env's diagnosis hook"):
        chosen_reward(toy, resume=False)


def test_a_sweep_of_auto_runs_skips_them_when_rerun_and_reports_them_as_auto(tmp_path):
    """A sweep's ``rewards: [auto]``: the run's config.json holds the reward its diagnosis
    chose and ``requested_reward: auto``, so the same sweep finds it done (before, the chosen
    reward differed from the sweep's ``auto`` and the rerun was refused); a sweep asking for the
    chosen reward by name does not take the auto run as its own, and the report files it as
    the method ``auto``, not pooled with hand-picked runs of the chosen reward."""
    import dataclasses

    from seqreward.errors import UsageError
    from seqreward.experiments.report.records import discover_runs
    from seqreward.experiments.sweep import plan_sweep, run_sweep, sweep_from_mapping
    from seqreward.experiments.sweep.status import run_status

    spec = {"env": "nav", "tasks": ["variable-pace"], "rewards": ["auto"], "seeds": [3]}
    sweep = sweep_from_mapping({**spec, "steps": 256, "eval_every": 128})
    run_sweep(sweep, tmp_path, workers=1, progress=False)
    [(run, status)] = plan_sweep(sweep, tmp_path)
    assert status == "done"
    record = json.loads((run.path / "config.json").read_text())
    chosen = record["config"]["reward"]
    assert record["requested_reward"] == "auto" and chosen != "auto"
    by_name = dataclasses.replace(run, config=dataclasses.replace(run.config, reward=chosen))
    with pytest.raises(UsageError, match="holds a run of reward='auto'"):
        run_status(by_name)
    records, _ = discover_runs(tmp_path)
    assert [r.reward for r in records] == ["auto"]
    import shutil

    from seqreward.cli import main

    # killed before its first checkpoint, resumed by train: trained again, still an auto run
    shutil.rmtree(run.path / "checkpoint")
    (run.path / "summary.json").unlink()
    assert main(["train", "nav", "--resume", str(run.path), "--no-progress"]) == 0
    assert json.loads((run.path / "config.json").read_text())["requested_reward"] == "auto"

    # a second auto run that chose other options, and a named reward's run beside them: one
    # setting (what auto chose is not a setting that splits its runs' tables)
    for reward, seed, options in (("auto", 4, {"tau": 9.0}), ("ot", 3, {})):
        copy = run.path.parent.parent / reward / f"seed{seed}"
        shutil.copytree(run.path, copy)
        saved = json.loads((copy / "config.json").read_text())
        saved["config"] |= {"seed": seed, "reward_options": options}
        if reward != "auto":
            saved["config"]["reward"] = reward
            del saved["requested_reward"]
        (copy / "config.json").write_text(json.dumps(saved))
    records, _ = discover_runs(tmp_path)
    assert sorted((r.reward, r.seed, r.setting) for r in records) == [
        ("auto", 3, "ppo"),
        ("auto", 4, "ppo"),
        ("ot", 3, "ppo"),
    ]


def test_auto_refuses_options_it_would_drop_and_a_visual_humanoid_run(tmp_path, capsys):
    """auto chooses the reward's options, so options given with it are refused, not dropped;
    the humanoid's diagnosis is on the state distance (temperatures in metres), so auto with
    --distance visual is refused, and so is `diagnose humanoid --distance visual`."""
    from seqreward.cli import main
    from seqreward.envs.nav import NavConfig
    from seqreward.errors import UsageError

    with pytest.raises(UsageError, match="--reward auto chooses the reward and its options"):
        NavConfig(demo="variable-pace", reward="auto", reward_options={"tau": 0.5}, steps=64)
    from seqreward.experiments.sweep import sweep_from_mapping

    sweep = sweep_from_mapping(  # refused before the sweep starts, not in the middle of it
        {"env": "nav", "tasks": ["variable-pace"], "rewards": ["auto", "ot"], "seeds": [0]}
        | {"steps": 64, "reward_options": {"tau": 0.5}}
    )
    with pytest.raises(UsageError, match="set them per_reward"):
        sweep.runs(tmp_path)
    from seqreward.envs.humanoid.run import HumanoidConfig

    with pytest.raises(UsageError, match="--reward auto: the diagnosis scores the state distance"):
        HumanoidConfig(reward="auto", distance="visual")
    assert main(["diagnose", "humanoid", "--distance", "visual", "--no-progress"]) == 2
    assert "scores the state distance" in capsys.readouterr().err
