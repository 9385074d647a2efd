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
