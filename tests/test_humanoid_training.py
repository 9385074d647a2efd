"""SAC and CrossQ on the humanoid: short runs, and a finished run resumed with a larger step
budget (a killed run resumed: tests/test_resume.py)."""

import csv
import json

import pytest


def replay_buffer(run):
    import pickle

    return pickle.loads((run / "checkpoint" / "replay_buffer.pkl").read_bytes())


@pytest.mark.slow
def test_resume_with_a_larger_budget_grows_the_buffer_and_keeps_the_reward_scale(tmp_path, capsys):
    import pickle

    import numpy as np

    from seqreward.cli import main
    from seqreward.envs.humanoid.run import HumanoidConfig, HumanoidRun

    run = tmp_path / "run"
    config = HumanoidConfig(
        steps=960,
        n_envs=4,
        episode_length=60,
        learning_starts=240,
        updates_per_step=4 / 240,  # 4 updates per rollout of 4 x 60 steps
        eval_every=480,
        eval_episodes=1,
        eval_varied_episodes=0,
        checkpoint_every=240,
        first_episode_scale=10.0,
    )
    HumanoidRun(config, run, progress=False).run()
    first = replay_buffer(run)
    assert first.buffer_size * first.n_envs == 960  # min(1e6, steps) of the first budget
    assert first.full and first.labelled.all()
    scale = pickle.loads((run / "checkpoint" / "state.pkl").read_bytes())["episode_scale"]
    assert scale is not None and scale > 0

    assert (
        main(["train", "humanoid", "--resume", str(run), "--steps", "2400", "--no-progress"]) == 0
    )
    assert "after 2400 steps" in capsys.readouterr().out
    summary = json.loads((run / "summary.json").read_text())
    assert summary["steps"] == 2400
    with (run / "metrics.csv").open() as handle:
        steps = [int(row["step"]) for row in csv.DictReader(handle)]
    assert steps == [480, 960, 1440, 1920, 2400]  # every evaluation once, none repeated or lost
    grown = replay_buffer(run)
    # the capacity follows the new budget: min(1e6, 2400), and holds every step exactly once
    assert grown.buffer_size * grown.n_envs == 2400
    assert grown.full and grown.pos == 0 and grown.labelled.all()
    per_env = 960 // 4  # the first run's transitions kept, oldest first, then the new ones
    np.testing.assert_array_equal(grown.observations[:per_env], first.observations)
    np.testing.assert_array_equal(grown.actions[:per_env], first.actions)
    new = grown.observations[per_env:].reshape(-1, grown.observations.shape[-1])
    assert len(np.unique(new, axis=0)) == len(new)  # no transition stored twice
    state = pickle.loads((run / "checkpoint" / "state.pkl").read_bytes())
    assert state["num_timesteps"] == 2400
    assert state["episode_scale"] == scale  # fixed by the first run's first episode, kept
    saved = json.loads((run / "config.json").read_text())
    assert saved["env"] == "humanoid" and saved["config"]["first_episode_scale"] == 10.0


def stability_rewards(buffer):
    """The env's stability reward of every stored transition, recomputed from its next
    observation (``obs[0]`` is the torso height) and its action: (buffer_size, n_envs)."""
    import numpy as np

    from seqreward.envs.humanoid.env import SPAWN_HEIGHT, HumanoidSequenceEnv

    space = HumanoidSequenceEnv().action_space
    ctrl = space.low + (buffer.actions + 1.0) * 0.5 * (space.high - space.low)  # SB3's unscaling
    height = buffer.next_observations[..., 0].astype(np.float64)
    return np.exp(-((height - SPAWN_HEIGHT) ** 2)) - 0.1 * np.sum(ctrl**2, axis=-1)


def recomputed_rewards(buffer, config):
    """Every stored transition's reward recomputed without the run's code path: each stored
    next observation put back into a MuJoCo humanoid (qpos[2:] is the observation's first 22
    entries; x, y do not move geoms relative to the torso), its 18 geom positions relative to
    the torso, each env's episodes' sequence reward on them (``sequence_reward_fn(config)``;
    a full buffer, oldest first) plus the stability reward: (buffer_size, n_envs)."""
    import mujoco
    import numpy as np

    from seqreward.envs.humanoid.env import HumanoidSequenceEnv
    from seqreward.envs.humanoid.run import sequence_reward_fn

    assert buffer.full and buffer.pos == 0 and config.first_episode_scale is None
    rows, envs = buffer.rewards.shape
    length = config.episode_length
    model = HumanoidSequenceEnv().unwrapped.model
    data = mujoco.MjData(model)
    geoms = np.zeros((rows, envs, 18, 3))
    for t in range(rows):
        for k in range(envs):
            data.qpos[:] = 0.0
            data.qpos[2:] = buffer.next_observations[t, k, :22]
            mujoco.mj_kinematics(model, data)
            geoms[t, k] = data.geom_xpos - data.geom_xpos[1]
    episodes = geoms.transpose(1, 0, 2, 3).reshape(envs, rows // length, length, 18, 3)
    reward = sequence_reward_fn(config)
    sequence = np.stack([reward(episodes[:, e]) for e in range(rows // length)], axis=1)
    return sequence.reshape(envs, rows).T + stability_rewards(buffer)


@pytest.mark.parametrize(("reward", "uncertainty"), [("sdtw+", "distance"), ("roboclip", "none")])
def test_training_from_pixels(tmp_path, reward, uncertainty):
    import math

    import numpy as np

    from seqreward.envs.humanoid.run import HumanoidConfig, HumanoidRun, replay_final_policy

    config = HumanoidConfig(
        reward=reward,
        distance="visual",
        uncertainty=uncertainty,
        steps=80,
        n_envs=2,
        episode_length=20,
        learning_starts=40,
        updates_per_step=2 / 40,
        eval_every=80,
        eval_episodes=1,  # the evaluation's episode is the one write_video replays (seed 10,000)
        checkpoint_every=80,
    )
    summary = HumanoidRun(config, tmp_path / reward, progress=False).run()
    assert summary["steps"] == 80 and summary["reward_seconds"] > 0
    assert summary["reward_seconds"] <= summary["wall_seconds"]
    run = tmp_path / reward
    with np.load(run / "rollout_frames.npz") as data:  # as the default encoder reads frames
        frames = data["frames"]
    assert frames.shape == (20, 64, 128, 3)
    geoms = np.load(run / "rollout_geom_xpos.npy")
    if reward == "sdtw+":  # replaying the saved policy gives the same episode, to the bit
        replay_final_policy(run)
        np.testing.assert_array_equal(np.load(run / "rollout_geom_xpos.npy"), geoms)
        with np.load(run / "rollout_frames.npz") as data:
            np.testing.assert_array_equal(data["frames"], frames)
    if reward == "roboclip":  # one similarity per episode, paid at its last step only
        buffer = replay_buffer(run)
        sequence = buffer.rewards - stability_rewards(buffer)
        last = buffer.dones.astype(bool)  # the 20-step time limit: 2 episodes per env
        assert last.sum() == 80 // 20
        assert np.abs(sequence[~last]).max() < 1e-5
        assert (np.abs(sequence[last]) > 1e-3).all() and (np.abs(sequence[last]) <= 1.0).all()
    rows = list(csv.DictReader((tmp_path / reward / "metrics.csv").open()))
    assert math.isfinite(float(rows[-1]["sequence_return"]))
    # sdtw+: the evaluation's return is the visual reward of its episode's frames, replayed
    # (mutations tried: the evaluation's frames reversed in time; its placement seed + 1: each
    # fails here, where the isfinite check passed)
    if reward == "sdtw+":
        from seqreward.envs.humanoid.run import load_encoder, sequence_reward_fn

        visual = sequence_reward_fn(config, load_encoder(config))
        expected = float(visual(frames[None]).sum())
        assert float(rows[-1]["sequence_return"]) == pytest.approx(expected, rel=1e-5)
    assert (
        json.loads((tmp_path / reward / "config.json").read_text())["config"]["distance"]
        == "visual"
    )


def test_video_rewards_need_the_visual_distance():
    from seqreward.envs.humanoid.run import HumanoidConfig

    with pytest.raises(ValueError, match="--distance visual"):
        HumanoidConfig(reward="roboclip")
    with pytest.raises(ValueError, match="uncertainty"):
        HumanoidConfig(distance="visual", uncertainty="both")


def test_standing_control_trains_on_the_stability_reward_alone(tmp_path):
    import numpy as np

    from seqreward.envs.humanoid.run import HumanoidConfig, HumanoidRun, sequence_reward_fn

    config = HumanoidConfig(
        reward="none",
        task="left-arm-up",
        steps=240,
        n_envs=2,
        episode_length=60,
        learning_starts=120,
        updates_per_step=2 / 120,
        eval_every=240,
        eval_episodes=1,
        eval_varied_episodes=0,
        checkpoint_every=240,
    )
    geoms = np.random.default_rng(0).normal(size=(3, 60, 18, 3))
    np.testing.assert_array_equal(sequence_reward_fn(config)(geoms), np.zeros((3, 60)))
    summary = HumanoidRun(config, tmp_path / "control", progress=False).run()
    assert summary["reward"] == "none" and summary["steps"] == 240
    rows = list(csv.DictReader((tmp_path / "control" / "metrics.csv").open()))
    assert [float(r["sequence_return"]) for r in rows] == [0.0]
    # the return is the stability reward alone: positive while the humanoid is up
    assert float(rows[0]["return"]) > 0
    with pytest.raises(ValueError, match="first_episode_scale"):
        HumanoidConfig(reward="none", first_episode_scale=10.0)


def test_every_stored_reward_is_the_stability_reward_plus_its_episodes_sdtw_reward(tmp_path):
    """The replay buffer's rewards against an independent recomputation: each stored next
    observation put back into a MuJoCo humanoid (qpos[2:] is the observation's first 22
    entries; x, y do not move geoms relative to the torso), its 18 geom positions relative to
    the torso, each env's episodes' SDTW+ reward on them (sequence_reward_fn of the run's
    config) plus the stability reward of the stored action. Mutations tried: the episode
    rewards written one step late in the buffer (the ledger's positions shifted by one); the
    sequence reward computed on the geoms before each step (the reset frame first): each
    fails here, where tests/test_resume.py's sign-and-mean check passed."""
    import numpy as np

    from seqreward.envs.humanoid.run import HumanoidConfig, HumanoidRun

    config = HumanoidConfig(
        task="left-arm-up",
        steps=240,
        n_envs=2,
        episode_length=60,
        learning_starts=120,
        updates_per_step=2 / 120,
        eval_every=240,
        eval_episodes=1,
        eval_varied_episodes=0,
        checkpoint_every=240,
    )
    HumanoidRun(config, tmp_path / "run", progress=False).run()
    buffer = replay_buffer(tmp_path / "run")
    assert buffer.full and buffer.labelled.all() and buffer.rewards.shape == (120, 2)
    expected = recomputed_rewards(buffer, config)
    np.testing.assert_allclose(buffer.rewards, expected, rtol=1e-5, atol=1e-5)


def test_a_committed_humanoid_record_reads_as_the_update_ratio_it_trained_with():
    """gradient_steps=120 per rollout of 8 x 120 steps in every record before updates_per_step:
    0.125 and the same 120 updates per rollout."""
    import json
    from pathlib import Path

    from seqreward.envs.humanoid import HumanoidRun
    from seqreward.training.resume import resume_config

    run = Path(__file__).resolve().parents[1] / "results/humanoid-cpu/runs/right-arm-up/sdtw+"
    saved = json.loads((run / "crossq-seed1" / "config.json").read_text())["config"]
    assert saved["gradient_steps"] == 120
    config = resume_config(HumanoidRun, run / "crossq-seed1")
    assert config.updates_per_step == 0.125 and config.updates_per_rollout == 120
