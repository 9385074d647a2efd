"""Episode-end rewards reach SB3's buffers paired with their own episode, whatever happens.

The probe env's frame is its episode's id and the probe reward returns the frame, so each
transition's correct reward is the id stored in its own observation: any wrong pairing shows.
"""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from seqreward import sequence_reward
from seqreward.distance import euclidean_distance
from seqreward.envs.nav.env import DEMOS, GridNavEnv, grid_distance
from seqreward.integration import (
    EpisodeRewardLedger,
    EpisodeRewardVecEnv,
    SequenceReplayBuffer,
    SequenceReward,
    SequenceRolloutBuffer,
)

DEMO = DEMOS["constant-pace"]


class EpisodeIdEnv(gym.Env):
    """Observation ``[episode id, step]``; ``info["frame"]`` is the id; the env's reward is 0.

    Episode lengths cycle through ``lengths`` or, with ``random_lengths=(low, high)``, are drawn
    from a seeded RNG. ``never_terminates`` leaves the end to a TimeLimit wrapper.
    """

    def __init__(self, index, lengths=(4,), random_lengths=None, never_terminates=False):
        self.observation_space = spaces.Box(-1e6, 1e6, (2,), np.float32)
        self.action_space = spaces.Box(-1, 1, (1,), np.float32)
        self.index, self.lengths, self.never_terminates = index, lengths, never_terminates
        self.random_lengths = random_lengths
        self.rng = np.random.default_rng(index)
        self.episodes = 0

    def _obs(self):
        return np.array([self.id, self.t], dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.episodes += 1
        self.id = 1000 * (self.index + 1) + self.episodes
        if self.random_lengths is not None:
            self.length = int(self.rng.integers(*self.random_lengths))
        else:
            self.length = self.lengths[(self.episodes - 1) % len(self.lengths)]
        self.t = 0
        return self._obs(), {}

    def step(self, action):
        info = {"frame": self.id}
        self.t += 1
        terminated = self.t >= self.length and not self.never_terminates
        return self._obs(), 0.0, terminated, False, info


def id_reward(frames, open_end=False):
    """frames (B, T) of episode ids -> rewards (B, T): each step is rewarded with its episode's id
    (open-end episodes with minus their id, so the truncation rule shows)."""
    return -frames.astype(float) if open_end else frames.astype(float)


def make_venv(n_envs=3, time_limit=None, **env_kwargs):
    def factory(i):
        def make():
            env = EpisodeIdEnv(i, **env_kwargs)
            return TimeLimit(env, time_limit) if time_limit else env

        return make

    return EpisodeRewardVecEnv(DummyVecEnv([factory(i) for i in range(n_envs)]), id_reward)


class CheckedRollouts(SequenceRolloutBuffer):
    checked = 0
    stale_first_row = False  # set when SB3 reuses the observation from before an early stop

    def compute_returns_and_advantage(self, last_values, dones):
        super().compute_returns_and_advantage(last_values, dones)
        ids = self.observations[..., 0].copy()
        if type(self).stale_first_row:
            # learn(reset_num_timesteps=False) after a stop keeps SB3's _last_obs from before the
            # stopped step, whose episode had ended: the first step taken is the next episode's
            ids[0] += 1
            type(self).stale_first_row = False
        np.testing.assert_array_equal(self.rewards, ids)
        type(self).checked += 1


class CheckedReplay(SequenceReplayBuffer):
    sampled = 0
    stale = False  # see CheckedRollouts.stale_first_row: SB3 stores (old obs, new step) once

    def sample(self, batch_size, env=None):
        samples = super().sample(batch_size, env)
        rewards, obs = samples.rewards.numpy()[:, 0], samples.observations.numpy()[:, 0]
        wrong = np.abs(rewards) != obs
        if type(self).stale:
            wrong &= np.abs(rewards) != obs + 1
        assert not wrong.any(), (rewards[wrong], obs[wrong])
        type(self).sampled += batch_size
        return samples


class StopAtEpisodeEnd(BaseCallback):
    """Stops learn() at the first step after ``after`` calls where some episode ended."""

    def __init__(self, after):
        super().__init__()
        self.after = after

    def _on_step(self):
        return not (self.n_calls >= self.after and self.locals["dones"].any())


def ppo(venv, n_steps):
    CheckedRollouts.checked = 0
    return PPO(
        "MlpPolicy",
        venv,
        n_steps=n_steps,
        batch_size=n_steps * venv.num_envs,
        n_epochs=1,
        policy_kwargs={"net_arch": [8]},
        rollout_buffer_class=CheckedRollouts,
        rollout_buffer_kwargs={"episode_rewards": venv.ledger},
        seed=0,
        device="cpu",
    )


def sac(venv, buffer_size=60, algo=SAC):
    CheckedReplay.sampled = 0
    kwargs = {} if algo is not SAC else {"device": "cpu"}
    return algo(
        "MlpPolicy",
        venv,
        buffer_size=buffer_size,
        learning_starts=30,
        batch_size=16,
        policy_kwargs={"net_arch": [8]},
        replay_buffer_class=CheckedReplay,
        replay_buffer_kwargs={"episode_rewards": venv.ledger},
        seed=0,
        **kwargs,
    )


def assert_replay_labels_own_episodes(buffer, stale=0):
    upper = buffer.buffer_size if buffer.full else buffer.pos
    labelled = buffer.labelled[:upper]
    assert labelled.mean() > 0.5
    rewards, ids = buffer.rewards[:upper], buffer.observations[:upper, :, 0]
    wrong = labelled & (np.abs(rewards) != ids)
    assert wrong.sum() <= stale
    np.testing.assert_array_equal(np.abs(rewards[wrong]), ids[wrong] + 1)
    np.testing.assert_array_equal(rewards[~labelled], 0.0)  # the env's own reward only


@pytest.mark.parametrize(
    "env_kwargs",
    [{"lengths": (4,)}, {"lengths": (3, 5, 8, 1, 7)}],  # fixed; different lengths tiling n_steps
    ids=["fixed", "varying"],
)
def test_ppo_pairs_each_step_with_its_own_episode(env_kwargs):
    venv = EpisodeRewardVecEnv(
        DummyVecEnv(
            [lambda: EpisodeIdEnv(0, **env_kwargs), lambda: EpisodeIdEnv(1, lengths=(2, 6))]
        ),
        id_reward,
    )  # staggered: env 1's episodes end at other steps than env 0's
    model = ppo(venv, n_steps=8)
    model.learn(total_timesteps=2 * 8 * 6)
    assert CheckedRollouts.checked == 6
    assert venv.ledger.pending() == 0


@pytest.mark.parametrize("reset_num_timesteps", [True, False])
def test_ppo_early_stop_then_learn_again(reset_num_timesteps):
    """The stop drops the rollout holding the finished episode's last step; the next learn()
    must not hand that episode's rewards to the following episodes (all of the same length)."""
    venv = make_venv(lengths=(4,))
    model = ppo(venv, n_steps=4)
    model.learn(total_timesteps=3 * 4 * 5, callback=StopAtEpisodeEnd(after=6))
    assert CheckedRollouts.checked == 1
    CheckedRollouts.stale_first_row = not reset_num_timesteps
    model.learn(total_timesteps=3 * 4 * 8, reset_num_timesteps=reset_num_timesteps)
    assert CheckedRollouts.checked == 9


def test_ppo_refuses_rollouts_that_end_inside_an_episode():
    with pytest.raises(RuntimeError, match="multiple of the episode length"):
        ppo(make_venv(random_lengths=(2, 9)), n_steps=6).learn(total_timesteps=3 * 6 * 4)
    venv = EpisodeRewardVecEnv(DummyVecEnv([GridNavEnv] * 2), nav_reward(), frame_key="cell")
    with pytest.raises(RuntimeError, match="multiple of the episode length"):
        ppo(venv, n_steps=6).learn(total_timesteps=12)


@pytest.mark.parametrize(
    "env_kwargs",
    [
        {"lengths": (4,)},
        {"random_lengths": (1, 12)},
        {"lengths": (1, 9, 3, 14), "time_limit": 10},  # staggered ends, TimeLimit truncation
    ],
    ids=["fixed", "random", "staggered-truncated"],
)
def test_sac_pairs_each_step_with_its_own_episode(env_kwargs):
    venv = make_venv(**env_kwargs)
    model = sac(venv, buffer_size=60)  # 20 slots per env: the buffer wraps many times
    model.learn(total_timesteps=3 * 150)
    assert CheckedReplay.sampled > 1000
    assert_replay_labels_own_episodes(model.replay_buffer)


@pytest.mark.parametrize("reset_num_timesteps", [True, False])
def test_sac_early_stop_then_learn_again(reset_num_timesteps):
    venv = make_venv(random_lengths=(2, 9))
    model = sac(venv, buffer_size=600)
    model.learn(total_timesteps=3 * 40, callback=StopAtEpisodeEnd(after=20))
    sampled = CheckedReplay.sampled
    CheckedReplay.stale = not reset_num_timesteps
    model.learn(total_timesteps=3 * 60, reset_num_timesteps=reset_num_timesteps)
    assert CheckedReplay.sampled > sampled
    assert_replay_labels_own_episodes(model.replay_buffer, stale=0 if reset_num_timesteps else 3)
    # the episodes running at the stop (<= 8 steps each) are unlabelled only when reset() dropped
    # them: the last running steps of the second learn() and, after a reset, those of the stop
    unlabelled = (~model.replay_buffer.labelled[: model.replay_buffer.pos]).sum()
    assert unlabelled <= 3 * 8 * (2 if reset_num_timesteps else 1)
    CheckedReplay.stale = False


def test_crossq_pairs_each_step_with_its_own_episode():
    sbx = pytest.importorskip("sbx")
    venv = make_venv(random_lengths=(1, 12))
    model = sac(venv, buffer_size=60, algo=sbx.CrossQ)
    model.learn(total_timesteps=3 * 60, callback=StopAtEpisodeEnd(after=30))
    model.learn(total_timesteps=3 * 60)
    assert CheckedReplay.sampled > 0
    assert_replay_labels_own_episodes(model.replay_buffer)


def test_reset_drops_rewards_no_buffer_claimed():
    venv = make_venv(n_envs=2, lengths=(2,))
    venv.reset()
    ids = []
    for _ in range(2):
        *_, infos = venv.step(np.zeros((2, 1)))
        ids.append(infos[0]["episode_id"])
    assert ids[0] == ids[1] and venv.ledger.pending() == 2
    venv.reset()
    assert venv.ledger.pending() == 0
    *_, infos = venv.step(np.zeros((2, 1)))
    assert infos[0]["episode_id"] not in ids and infos[0]["episode_step"] == 0


def test_truncation_rule_picks_the_reward_per_episode():
    """Terminated episodes are scored as complete; with truncation='open-end' those cut by the
    TimeLimit get the reward function's open-end score (here: minus the id)."""
    for truncation, sign in (("complete", 1.0), ("open-end", -1.0)):
        venv = EpisodeRewardVecEnv(
            DummyVecEnv([lambda: TimeLimit(EpisodeIdEnv(0, lengths=(3, 9)), 5)]),
            id_reward,
            truncation=truncation,
        )
        venv.reset()
        ends = []
        for _ in range(8):  # a terminated 3-step episode, then one truncated at 5 steps
            *_, dones, infos = venv.step(np.zeros((1, 1)))
            if dones[0]:
                ends.append(infos[0]["sequence_rewards"])
        np.testing.assert_array_equal(ends[0], np.full(3, 1001.0))
        np.testing.assert_array_equal(ends[1], sign * np.full(5, 1002.0))


def test_open_end_needs_a_dtw_method():
    reward = SequenceReward(DEMO, grid_distance(), "ot", transform="linear", max_cost=6)
    with pytest.raises(ValueError, match="needs a DTW method"):
        EpisodeRewardVecEnv(DummyVecEnv([GridNavEnv]), reward, truncation="open-end")


def test_reward_normalisers_are_refused_with_the_fix():
    inner = DummyVecEnv([lambda: EpisodeIdEnv(0)])
    with pytest.raises(ValueError, match="norm_reward=False"):
        EpisodeRewardVecEnv(VecNormalize(inner, norm_reward=True), id_reward)
    with pytest.raises(ValueError, match="NormalizeReward"):
        EpisodeRewardVecEnv(
            DummyVecEnv([lambda: gym.wrappers.NormalizeReward(EpisodeIdEnv(0))]), id_reward
        )
    EpisodeRewardVecEnv(VecNormalize(inner, norm_reward=False), id_reward)  # obs only: fine
    venv = VecNormalize(make_venv(), norm_reward=True)  # above the wrapper: off-policy sampling
    model = SAC(
        "MlpPolicy",
        venv,
        learning_starts=20,
        replay_buffer_class=SequenceReplayBuffer,
        replay_buffer_kwargs={"episode_rewards": venv.venv.ledger},
        device="cpu",
    )
    with pytest.raises(ValueError, match="first_episode_scale"):
        model.learn(60)


def test_first_episode_scale_is_fixed_by_the_first_episode():
    """The releases' rule: every reward times 10 / (|first episode's return| + 1e-5)."""
    cells = np.array([[[0, 3], [1, 4], [2, 3]], [[0, 2], [0, 1], [1, 0]]])
    plain = SequenceReward(DEMO, grid_distance(), "sdtw", transform="linear", max_cost=6)
    scaled = SequenceReward(
        DEMO, grid_distance(), "sdtw", transform="linear", max_cost=6, first_episode_scale=10
    )
    first = plain(cells)
    factor = 10 / (abs(first[0].sum()) + 1e-5)
    np.testing.assert_allclose(scaled(cells), factor * first)
    assert scaled.episode_scale == pytest.approx(factor)
    later = cells[::-1]  # a later call keeps the first factor
    np.testing.assert_allclose(scaled(later), factor * plain(later))
    assert abs(scaled(cells)[0].sum()) == pytest.approx(10, rel=1e-4)
    with pytest.raises(ValueError, match="first_episode_scale"):
        SequenceReward(DEMO, grid_distance(), "sdtw", first_episode_scale=0)


def nav_reward():
    return SequenceReward(DEMO, grid_distance(), "sdtw+", transform="linear", max_cost=6)


def test_ppo_learns_only_from_relabelled_rewards():
    """At every update the buffer's rewards equal the sequence rewards of the recorded episodes,
    recomputed independently from the cells stored in the observations."""
    reward_fn = nav_reward()
    envs = [lambda: GridNavEnv(observation="coords")] * 4  # observation (row/2, col/4, t/8)
    venv = EpisodeRewardVecEnv(DummyVecEnv(envs), reward_fn, frame_key="cell")
    checked = []

    class CheckBuffer(BaseCallback):
        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:  # runs after compute_returns_and_advantage
            buffer = self.model.rollout_buffer
            obs = buffer.observations  # (n_steps, n_envs, 3): the cell *before* each step
            for env in range(buffer.n_envs):
                before = np.rint(obs[:, env, :2] * [2, 4]).astype(int)
                cells = np.vstack([before[1:], self.locals["infos"][env]["cell"]])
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
        rollout_buffer_kwargs={"episode_rewards": venv.ledger},
        seed=0,
        device="cpu",
    )
    model.learn(total_timesteps=4 * 8 * 3, callback=CheckBuffer())
    assert len(checked) == 3
    assert venv.ledger.pending() == 0


def _replay(n_envs, size):
    ledger = EpisodeRewardLedger(n_envs)
    buffer = SequenceReplayBuffer(
        size,
        spaces.Box(-1, 1, (1,)),
        spaces.Box(-1, 1, (1,)),
        n_envs=n_envs,
        episode_rewards=ledger,
        device="cpu",
    )
    return ledger, buffer


def test_replay_buffer_hides_running_episodes():
    _, buffer = _replay(1, 10)
    obs = np.zeros((1, 1), dtype=np.float32)
    for t in range(3):
        info = [{"episode_id": 0, "episode_step": t}]
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.zeros(1), info)
    with pytest.raises(RuntimeError, match="no finished episode"):
        buffer.sample(4)
    with pytest.raises(RuntimeError, match="no sequence reward was computed"):
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.ones(1), info)
    with pytest.raises(RuntimeError, match="episode_id"):
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), np.ones(1), [{}])


def test_wrapper_requires_the_frame_in_info():
    venv = EpisodeRewardVecEnv(DummyVecEnv([GridNavEnv]), nav_reward(), frame_key="frame")
    venv.reset()
    with pytest.raises(KeyError, match="info\\['frame'\\]"):
        venv.step(np.array([0]))


def test_replay_buffer_keeps_float64_observations_as_the_float32_the_networks_read():
    ledger = EpisodeRewardLedger(1)
    space = spaces.Box(-np.inf, np.inf, (3,), dtype=np.float64)
    buffer = SequenceReplayBuffer(
        8, space, spaces.Box(-1, 1, (1,)), n_envs=1, episode_rewards=ledger, device="cpu"
    )
    assert buffer.observations.dtype == buffer.next_observations.dtype == np.float32
    rng = np.random.default_rng(0)
    stored = []
    for t in range(4):
        obs = rng.normal(size=(1, 3))
        stored.append(obs[0].astype(np.float32))
        done = np.array([t == 3], dtype=float)
        if done[0]:
            ledger.record(0, 0, np.arange(4.0))
        info = [{"episode_id": 0, "episode_step": t}]
        buffer.add(obs, obs, np.zeros((1, 1)), np.zeros(1), done, info)
    batch = buffer.sample(16)
    got = batch.observations.numpy()
    assert got.dtype == np.float32
    for row, reward in zip(got, batch.rewards.numpy()[:, 0], strict=True):
        np.testing.assert_array_equal(row, stored[int(reward)])  # reward t labels step t


class RecordObservations(gym.Wrapper):
    """Records, outside the VecEnv, the observation every step returns: ``episodes[k]`` is the
    (T, ...) observations after the steps of the env's k-th episode (the last one still runs)."""

    def __init__(self, env):
        super().__init__(env)
        self.episodes = []

    def reset(self, **kwargs):
        self.episodes.append([])
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, *rest = self.env.step(action)
        self.episodes[-1].append(np.array(obs))
        return obs, *rest


class FirstComponentReward:
    """frames (B, T, D) -> rewards (B, T) = frames[..., 0]; keeps every episode it scored."""

    def __init__(self):
        self.received = []

    def __call__(self, frames, open_end=False):
        assert frames.ndim == 3
        self.received.extend(np.array(episode) for episode in frames)
        return frames[..., 0].astype(float)


OBSERVATION_ENVS = {  # episodes ending at different steps, by termination or by time limit
    "pendulum": lambda i: gym.make("Pendulum-v1", max_episode_steps=(3, 5, 4)[i]),
    "probe": lambda i: EpisodeIdEnv(i, random_lengths=(1, 7)),
}


@pytest.mark.parametrize("name", list(OBSERVATION_ENVS))
def test_frame_key_none_scores_the_observations_after_each_step(name):
    """The reward function gets exactly each episode's observations, its last step's included
    (``info["terminal_observation"]``, not the next episode's reset observation)."""
    recorders = [RecordObservations(OBSERVATION_ENVS[name](i)) for i in range(3)]
    reward_fn = FirstComponentReward()
    venv = EpisodeRewardVecEnv(
        DummyVecEnv([lambda r=r: r for r in recorders]), reward_fn, frame_key=None
    )
    venv.reset()
    rng = np.random.default_rng(0)
    ends = [0, 0, 0]
    for _ in range(40):
        obs, _, dones, infos = venv.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
        for i in np.flatnonzero(dones):
            episode = np.stack(recorders[i].episodes[ends[i]])
            np.testing.assert_array_equal(infos[i]["sequence_rewards"], episode[:, 0])
            assert not np.array_equal(obs[i], episode[-1])  # obs is the next episode's reset
            ends[i] += 1
    assert min(ends) >= 5
    finished = [np.stack(e) for r, n in zip(recorders, ends, strict=True) for e in r.episodes[:n]]
    assert len(reward_fn.received) == len(finished)
    for episode in finished:  # batches mix envs: match each recorded episode once
        match = [k for k, got in enumerate(reward_fn.received) if np.array_equal(got, episode)]
        assert len(match) == 1
        assert reward_fn.received[match[0]].dtype == np.float32
        del reward_fn.received[match[0]]


def test_frame_key_callable_gets_each_envs_obs_and_info_after_the_step():
    calls = []

    def frame(obs, info):
        calls.append((np.array(obs), dict(info)))
        return np.array([info["frame"], obs[1]])  # (episode id, step count after the step)

    reward_fn = FirstComponentReward()
    venv = EpisodeRewardVecEnv(
        DummyVecEnv([lambda i=i: EpisodeIdEnv(i, random_lengths=(1, 6)) for i in range(2)]),
        reward_fn,
        frame_key=frame,
    )
    venv.reset()
    n_ends = 0
    for _ in range(30):
        *_, dones, infos = venv.step(np.zeros((2, 1)))
        for i in np.flatnonzero(dones):
            n_ends += 1
            (ids,) = {int(r) for r in infos[i]["sequence_rewards"]}  # one episode's id
            assert ids == infos[i]["terminal_observation"][0]
    assert n_ends > 6
    assert len(calls) == 2 * 30
    for obs, info in calls:  # unbatched obs; at an episode end, the terminal observation
        assert obs.shape == (2,) and obs[0] == info["frame"]
    for episode in reward_fn.received:  # steps 1..T of one episode, in order
        np.testing.assert_array_equal(episode[:, 1], np.arange(1, len(episode) + 1))


class DictObservationEnv(EpisodeIdEnv):
    def __init__(self, index, **kwargs):
        super().__init__(index, **kwargs)
        self.observation_space = spaces.Dict({"state": self.observation_space})

    def _obs(self):
        return {"state": super()._obs()}


def test_frame_key_of_the_wrong_kind_is_refused_with_the_fix():
    inner = DummyVecEnv([lambda: EpisodeIdEnv(0)])
    for wrong in (3, ["frame"], b"frame"):
        with pytest.raises(TypeError, match=r"frame_key must be a str .* callable .* or None"):
            EpisodeRewardVecEnv(inner, id_reward, frame_key=wrong)
    dict_env = DummyVecEnv([lambda: DictObservationEnv(0, lengths=(3,))])
    with pytest.raises(TypeError, match=r"frame_key=None .* Dict.*obs\[.state.\]"):
        EpisodeRewardVecEnv(dict_env, id_reward, frame_key=None)
    reward_fn = FirstComponentReward()  # the suggested fix works: a callable picks the frame
    venv = EpisodeRewardVecEnv(dict_env, reward_fn, frame_key=lambda obs, info: obs["state"])
    venv.reset()
    for _ in range(3):
        venv.step(np.zeros((1, 1)))
    np.testing.assert_array_equal(reward_fn.received[0], [[1001, 1], [1001, 2], [1001, 3]])


def test_sac_trains_on_pendulum_with_the_observation_as_the_frame():
    """A plain gymnasium env, no wrapper: SAC trains (its updates run; 300 steps teach a
    pendulum nothing, so no learning is claimed) on env reward + the sequence reward of the
    observations, and every stored transition carries its own episode's reward at its step.
    Mutation tried: the episode's rewards written one step late into the buffer: fails."""
    angles = np.linspace(np.pi, 0, 20)  # swing up to upright
    demo = np.stack([np.cos(angles), np.sin(angles), np.zeros(20)], axis=1)
    reward_fn = SequenceReward(demo, euclidean_distance, "sdtw+")
    env = DummyVecEnv([lambda: gym.make("Pendulum-v1", max_episode_steps=50)])
    venv = EpisodeRewardVecEnv(env, reward_fn, frame_key=None)

    class Record(BaseCallback):
        env_rewards, sequence_rewards = [], []

        def _on_step(self):
            self.env_rewards.append(float(self.locals["rewards"][0]))
            if self.locals["dones"][0]:
                self.sequence_rewards.append(self.locals["infos"][0]["sequence_rewards"])
            return True

    model = SAC(
        "MlpPolicy",
        venv,
        buffer_size=1000,
        learning_starts=100,
        batch_size=32,
        policy_kwargs={"net_arch": [16]},
        replay_buffer_class=SequenceReplayBuffer,
        replay_buffer_kwargs={"episode_rewards": venv.ledger},
        seed=0,
        device="cpu",
    )
    model.learn(total_timesteps=300, callback=Record())
    assert model.num_timesteps == 300 and model._n_updates > 150
    buffer = model.replay_buffer
    assert buffer.pos == 300 and buffer.labelled[:300].all() and venv.ledger.pending() == 0
    assert len(Record.sequence_rewards) == 6
    episodes = buffer.next_observations[:300, 0].reshape(6, 50, 3)  # SB3's own next obs
    np.testing.assert_allclose(np.concatenate(Record.sequence_rewards), reward_fn(episodes).ravel())
    np.testing.assert_allclose(
        buffer.rewards[:300, 0],
        np.array(Record.env_rewards) + np.concatenate(Record.sequence_rewards),
        rtol=1e-5,
    )


class CounterEnv(gym.Env):
    """``info["frame"]`` is the step index (as a (1,) position), so an episode cut after k steps
    has followed the first k frames of the demonstration ``0, 1, 2, ...`` exactly."""

    observation_space = spaces.Box(-1e6, 1e6, (1,), np.float32)
    action_space = spaces.Box(-1, 1, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        info = {"frame": np.array([float(self.t)])}
        self.t += 1
        return np.full(1, self.t, np.float32), 0.0, False, False, info


@pytest.mark.parametrize("truncation", ["open-end", "complete"])
def test_open_end_scores_a_cut_episode_against_the_demo_prefix_it_followed(truncation):
    """A real DTW+ reward through the wrapper: an episode cut by its time limit after 5 steps of
    the 10-frame demonstration, each step exactly on the next demo frame. Open-end: every step
    is matched at zero cost (similarity exp(0) = 1) and the progress bonus counts the demo
    frames passed, so step t earns 1 + t, by hand. Complete matching must also align the last
    step with the five unvisited frames, and pays less there."""
    demo = np.arange(10.0)[:, None]
    reward = SequenceReward(demo, euclidean_distance, "dtw+")
    venv = EpisodeRewardVecEnv(
        DummyVecEnv([lambda: TimeLimit(CounterEnv(), 5)]), reward, truncation=truncation
    )
    venv.reset()
    for _ in range(5):
        *_, dones, infos = venv.step(np.zeros((1, 1)))
    assert dones[0] and infos[0]["TimeLimit.truncated"]
    rewards = infos[0]["sequence_rewards"]
    if truncation == "open-end":
        np.testing.assert_allclose(rewards, [1.0, 2.0, 3.0, 4.0, 5.0])
    else:
        np.testing.assert_allclose(rewards[:4], [1.0, 2.0, 3.0, 4.0])
        assert rewards[4] < 5.0 - 0.5
        cost = euclidean_distance(np.arange(5.0)[None, :, None], demo)
        np.testing.assert_allclose(rewards, sequence_reward(cost, "dtw+")[0])


def test_n_step_samples_equal_sb3s_n_step_buffer_on_the_same_transitions():
    """Three-step returns over episodes that end by termination and by the time limit, with the
    sequence rewards labelled at their ends: every labelled step's sample equals SB3's
    NStepReplayBuffer's on a copy of the same arrays (returns, discounts, next observation,
    done), and windows cut by both kinds of end occur."""
    from stable_baselines3.common.buffers import NStepReplayBuffer

    venv = make_venv(random_lengths=(1, 9), time_limit=5)
    kwargs = {"episode_rewards": venv.ledger, "n_steps": 3, "gamma": 0.9}
    model = SAC(
        "MlpPolicy",
        venv,
        buffer_size=120,
        learning_starts=10_000,  # no updates: only the buffer is under test
        replay_buffer_class=SequenceReplayBuffer,
        replay_buffer_kwargs=kwargs,
        seed=0,
    )
    model.learn(total_timesteps=3 * 50)  # 50 steps per env: 2.5 laps of the 40-step buffer
    ours = model.replay_buffer
    assert ours.full
    peer = NStepReplayBuffer(
        120, venv.observation_space, venv.action_space, n_envs=3, n_steps=3, gamma=0.9
    )
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        setattr(peer, name, getattr(ours, name).copy())
    peer.pos, peer.full = ours.pos, ours.full
    # SB3 draws each sample's env itself: seed its draw, and compare where it drew the env of a
    # labelled step (ours samples labelled steps only)
    positions, envs = np.nonzero(ours.labelled)
    np.random.seed(5)  # noqa: NPY002 (SB3 draws from numpy's global RNG)
    keep = np.random.randint(0, 3, size=len(positions)) == envs  # noqa: NPY002
    np.random.seed(5)  # noqa: NPY002
    reference = peer._get_samples(positions)
    positions, envs = positions[keep], envs[keep]
    mine = ours._samples_at(positions, envs, None)
    for field in ("observations", "actions", "next_observations", "dones", "rewards", "discounts"):
        want = getattr(reference, field).numpy()[keep]
        np.testing.assert_array_equal(getattr(mine, field).numpy(), want, err_msg=field)
    summed = np.round(np.log(mine.discounts.numpy()[:, 0]) / np.log(0.9)).astype(int)
    assert len(positions) > 20 and set(summed) == {1, 2, 3}  # full windows and cut ones
    last = (positions + summed - 1) % ours.buffer_size
    cut = summed < 3
    assert ours.timeouts[last[cut], envs[cut]].any()  # cut by the time limit
    assert not ours.timeouts[last[cut], envs[cut]].all()  # and by termination
    # an episode's reward is its id at every step: a full window is id x (1 + 0.9 + 0.81)
    ids = ours.observations[positions, envs, 0]
    full = summed == 3
    np.testing.assert_allclose(mine.rewards.numpy()[full, 0], ids[full] * 2.71, rtol=1e-6)
    with pytest.raises(ValueError, match="n_steps must be >= 1"):
        SequenceReplayBuffer(
            8, *[spaces.Box(-1, 1, (1,))] * 2, episode_rewards=venv.ledger, n_steps=0
        )


class StepRewardEnv(EpisodeIdEnv):
    """:class:`EpisodeIdEnv` whose own reward is ``0.25 x`` the step number (1, 2, ...)."""

    def step(self, action):
        obs, _, terminated, truncated, info = super().step(action)
        return obs, 0.25 * self.t, terminated, truncated, info


@pytest.mark.parametrize(
    ("weight", "sequence"), [(0.0, True), (2.0, True), (1.0, False)], ids=["0", "2", "env-only"]
)
def test_the_buffer_holds_the_weighted_env_reward_plus_the_sequence_reward(weight, sequence):
    """A stored reward is env_reward_weight x the env's own reward plus the episode's sequence
    reward at that step, computed here by hand: 0.25 x step + episode id (no sequence reward
    when reward_fn is None: ``--reward env``)."""
    envs = DummyVecEnv([lambda i=i: StepRewardEnv(i, lengths=(5,)) for i in range(2)])
    venv = EpisodeRewardVecEnv(envs, id_reward if sequence else None, env_reward_weight=weight)
    model = SAC(
        "MlpPolicy",
        venv,
        buffer_size=40,
        learning_starts=1000,  # no update: the buffer's contents alone are under test
        policy_kwargs={"net_arch": [8]},
        replay_buffer_class=SequenceReplayBuffer,
        replay_buffer_kwargs={"episode_rewards": venv.ledger},
        seed=0,
        device="cpu",
    )
    model.learn(total_timesteps=20)  # two 5-step episodes per env
    buffer = model.replay_buffer
    ids, steps = buffer.observations[:10, :, 0], buffer.observations[:10, :, 1] + 1
    expected = weight * 0.25 * steps + (ids if sequence else 0.0)
    assert buffer.labelled[:10].all()
    np.testing.assert_allclose(buffer.rewards[:10], expected, rtol=1e-6)


def test_a_negative_env_reward_weight_is_refused():
    with pytest.raises(ValueError, match="env_reward_weight must be a number >= 0"):
        EpisodeRewardVecEnv(DummyVecEnv([lambda: EpisodeIdEnv(0)]), id_reward, env_reward_weight=-1)
