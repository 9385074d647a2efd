"""SAC on the humanoid: a short run, and a killed run resumed with no lost or repeated steps."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

ARGS = [
    "--steps",
    "3840",
    "--learning-starts",
    "960",
    "--gradient-steps",
    "5",
    "--eval-every",
    "960",
    "--eval-episodes",
    "1",
    "--checkpoint-every",
    "960",
    "--no-progress",
]


def train(*args, **kwargs):
    env = {**os.environ, "MUJOCO_GL": "egl"}
    command = [sys.executable, "-m", "seqreward.cli", "train", "humanoid", *args]
    return subprocess.Popen(
        command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kwargs
    )


def checkpoint_steps(run):
    state = run / "checkpoint" / "state.pkl"
    if not state.is_file():
        return 0
    import pickle

    return pickle.loads(state.read_bytes())["num_timesteps"]


@pytest.mark.slow
def test_killed_run_resumes_without_lost_or_repeated_steps(tmp_path):
    run = tmp_path / "run"
    process = train("--out", str(run), *ARGS)
    deadline = time.time() + 300
    while checkpoint_steps(run) < 1920 and time.time() < deadline and process.poll() is None:
        time.sleep(0.2)
    assert process.poll() is None, process.stderr.read().decode()[-2000:]
    process.send_signal(signal.SIGKILL)
    process.wait()
    killed_at = checkpoint_steps(run)
    assert 1920 <= killed_at < 3840
    assert not (run / "summary.json").exists()

    resumed = train("--resume", str(run), "--steps", "3840", "--no-progress")
    _, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err.decode()[-2000:]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["steps"] == 3840
    with (run / "metrics.csv").open() as handle:
        steps = [int(row["step"]) for row in csv.DictReader(handle)]
    assert steps == [960, 1920, 2880, 3840]  # every evaluation once: nothing lost or repeated
    config = json.loads((run / "config.json").read_text())["config"]
    assert config["task"] == "left-arm-out" and config["gradient_steps"] == 5
    for name in ("model.zip", "policy.gif", "metrics.csv"):
        assert (run / name).is_file()


@pytest.mark.slow
def test_crossq_trains_with_episode_end_rewards(tmp_path):
    pytest.importorskip("sbx")
    run = tmp_path / "crossq"
    args = ["--algo", "crossq", "--steps", "1920", "--learning-starts", "960"]
    args += ["--gradient-steps", "5", "--eval-every", "960", "--eval-episodes", "1"]
    process = train("--out", str(run), *args, "--no-progress")
    _, err = process.communicate(timeout=600)
    assert process.returncode == 0, err.decode()[-2000:]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["algo"] == "crossq" and summary["steps"] == 1920


@pytest.mark.parametrize(("reward", "uncertainty"), [("sdtw+", "distance"), ("roboclip", "none")])
def test_training_from_pixels(tmp_path, reward, uncertainty):
    import math

    from seqreward.training.humanoid import HumanoidConfig, train_humanoid

    config = HumanoidConfig(
        reward=reward,
        distance="visual",
        uncertainty=uncertainty,
        steps=80,
        n_envs=2,
        episode_length=20,
        learning_starts=40,
        gradient_steps=2,
        eval_every=80,
        eval_episodes=2,
        checkpoint_every=80,
    )
    summary = train_humanoid(config, tmp_path / reward, progress=False)
    assert summary["steps"] == 80 and summary["reward_seconds"] > 0
    rows = list(csv.DictReader((tmp_path / reward / "metrics.csv").open()))
    assert math.isfinite(float(rows[-1]["sequence_return"]))
    assert (
        json.loads((tmp_path / reward / "config.json").read_text())["config"]["distance"]
        == "visual"
    )


def test_video_rewards_need_the_visual_distance():
    from seqreward.training.humanoid import HumanoidConfig

    with pytest.raises(ValueError, match="--distance visual"):
        HumanoidConfig(reward="roboclip")
    with pytest.raises(ValueError, match="uncertainty"):
        HumanoidConfig(distance="visual", uncertainty="both")
