"""Episode-end rewards reach SB3's buffers before anything learns from them."""

import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from seqreward import sequence_reward
from seqreward.envs.gridnav import DEMOS, GridNavEnv, grid_distance
from seqreward.integration import (
    EpisodeRewardQueue,
    EpisodeRewardVecEnv,
    SequenceReplayBuffer,
    SequenceReward,
    SequenceRolloutBuffer,
)

DEMO = DEMOS["constant-pace"]


def nav_reward():
    return SequenceReward(DEMO, grid_distance(), "sdtw+", transform="linear", max_cost=6)


def test_ppo_learns_only_from_relabelled_rewards():
    """At every update the buffer's rewards equal the sequence rewards of the recorded episodes,
    recomputed independently from the cells stored in the observations."""
    reward_fn = nav_reward()
    venv = EpisodeRewardVecEnv(DummyVecEnv([GridNavEnv] * 4), reward_fn, frame_key="cell")
    checked = []

    class CheckBuffer(BaseCallback):
        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:  # runs after compute_returns_and_advantage
            buffer = self.model.rollout_buffer
            obs = buffer.observations  # (n_steps, n_envs, 3): the cell *before* each step
            for env in range(buffer.n_envs):
                before = np.rint(obs[:, env, :2] * [2, 4]).astype(int)
                after = np.vstack([before[1:], self.model._last_obs[env, :2] * [2, 4]])
                # the last step's next cell is the terminal one, stored by the wrapper's info
                cells = np.rint(after).astype(int)
                cells[-1] = self.locals["infos"][env]["cell"]
                expected = sequence_reward(
                    grid_distance()(cells, DEMO), "sdtw+", transform="linear", max_cost=6
                )
                np.testing.assert_allclose(buffer.rewards[:, env], expected, rtol=1e-6)
                assert (buffer.rewards[:, env] > 0).all()  # the env's own reward is 0
            checked.append(True)

    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=8,
        batch_size=32,
        n_epochs=1,
        rollout_buffer_class=SequenceRolloutBuffer,
        rollout_buffer_kwargs={"episode_rewards": venv.queue},
        seed=0,
        device="cpu",
    )
    model.learn(total_timesteps=4 * 8 * 3, callback=CheckBuffer())
    assert len(checked) == 3
    assert venv.queue.pending() == 0


def test_ppo_refuses_rollouts_that_split_an_episode():
    venv = EpisodeRewardVecEnv(DummyVecEnv([GridNavEnv] * 2), nav_reward(), frame_key="cell")
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=6,
        batch_size=12,
        rollout_buffer_class=SequenceRolloutBuffer,
        rollout_buffer_kwargs={"episode_rewards": venv.queue},
        device="cpu",
    )
    with pytest.raises(RuntimeError, match="multiple of the episode length"):
        model.learn(total_timesteps=12)


def test_replay_buffer_labels_whole_episodes_and_survives_wrap_around():
    n_envs, length, size = 2, 5, 12  # SB3 keeps 12 // 2 = 6 slots per env: episodes wrap
    queue = EpisodeRewardQueue(n_envs)
    buffer = SequenceReplayBuffer(
        size,
        spaces.Box(-1, 1, (1,)),
        spaces.Box(-1, 1, (1,)),
        n_envs=n_envs,
        episode_rewards=queue,
        device="cpu",
    )
    rng = np.random.default_rng(0)
    np.random.seed(0)  # noqa: NPY002  (SB3 buffers sample from the global RNG)
    expected = {}
    for episode in range(6):  # 30 adds per env into 6 slots per env
        rewards = rng.random((n_envs, length)) + 1.0  # sequence rewards in [1, 2)
        for env in range(n_envs):
            for t in range(length):
                expected[(episode * 10 + t, env)] = rewards[env, t]
        for t in range(length):
            done = np.full(n_envs, t == length - 1)
            if done[0]:
                for env in range(n_envs):
                    queue.push(env, rewards[env])
            obs = np.full((n_envs, 1), episode * 10 + t, dtype=np.float32) / 100
            buffer.add(obs, obs, np.zeros((n_envs, 1)), np.zeros(n_envs), done, [{}] * n_envs)
            if buffer.labelled.any():
                samples = buffer.sample(64)
                # every sampled transition carries its sequence reward, never the placeholder 0
                assert (samples.rewards.numpy() >= 1.0).all()
    # the last add ended an episode, so every slot is labelled with its own episode's reward
    assert buffer.labelled.all()
    for pos in range(buffer.buffer_size):
        for env in range(n_envs):
            key = (round(float(buffer.observations[pos, env, 0]) * 100), env)
            assert buffer.rewards[pos, env] == pytest.approx(expected[key])
    assert queue.pending() == 0
    with pytest.raises(RuntimeError, match="no sequence reward"):
        buffer.add(obs, obs, np.zeros((n_envs, 1)), np.zeros(n_envs), np.ones(n_envs), [{}] * 2)


def test_replay_buffer_hides_running_episodes():
    queue = EpisodeRewardQueue(1)
    buffer = SequenceReplayBuffer(
        10,
        spaces.Box(-1, 1, (1,)),
        spaces.Box(-1, 1, (1,)),
        n_envs=1,
        episode_rewards=queue,
        device="cpu",
    )
    obs = np.zeros((1, 1), dtype=np.float32)
    for _ in range(3):
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.zeros(1), [{}])
    with pytest.raises(RuntimeError, match="no finished episode"):
        buffer.sample(4)


def test_wrapper_requires_the_frame_in_info():
    venv = EpisodeRewardVecEnv(DummyVecEnv([GridNavEnv]), nav_reward(), frame_key="frame")
    venv.reset()
    with pytest.raises(KeyError, match="info\\['frame'\\]"):
        venv.step(np.array([0]))
