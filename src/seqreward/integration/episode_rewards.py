"""Episode-end sequence rewards inside Stable-Baselines3, through its extension points.

A sequence reward needs the whole episode, so it cannot be returned by ``env.step``. Three
pieces cooperate, for any gymnasium env and any demonstration:

* :class:`SequenceReward` turns a batch of episodes' frames (B, T, ...) into rewards (B, T):
  a caller-supplied distance -> cost (B, T, M) -> :func:`seqreward.sequence_reward`.
* :class:`EpisodeRewardVecEnv` records each env's frame (``info[frame_key]``) after every step;
  when episodes end it scores them in one batched call and queues the rewards in an
  :class:`EpisodeRewardQueue` (and puts them in ``info["sequence_rewards"]``). The reward it
  returns per step is the env's own reward only.
* The buffers pop the queued rewards and *add* them to the stored env rewards before anything
  learns from them: :class:`SequenceRolloutBuffer` (PPO, A2C) in
  ``compute_returns_and_advantage`` before returns and advantages; :class:`SequenceReplayBuffer`
  (SAC, TD3, DQN, CrossQ) when the episode's last transition is added, and ``sample`` never
  returns a transition whose episode has not ended.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer, RolloutBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from seqreward.rewards import sequence_reward

Distance = Callable[[np.ndarray, np.ndarray], np.ndarray]


class SequenceReward:
    """Per-step rewards of whole episodes against one demonstration.

    Args:
        demo: (M, ...) demonstration frames, already in the space ``distance`` compares (for
            a visual distance: the demonstration's encodings).
        distance: ``(learner (B, T, ...), demo (M, ...)) -> cost (B, T, M)``.
        method: a :data:`seqreward.METHODS` name.
        scale: multiplies the rewards (1).
        featurize: optional ``frames (B, T, ...) -> (B, T, ...)`` applied to learner frames
            before the distance (e.g. a visual encoder: images -> encodings).
        step_weight: optional ``featurized (B, T, ...) -> (B, T)`` multiplying each step's
            reward after matching (e.g. the visual encoder's confidence).
        **options: passed to :func:`seqreward.sequence_reward`.
    """

    def __init__(
        self,
        demo: np.ndarray,
        distance: Distance,
        method: str = "sdtw+",
        scale: float = 1.0,
        featurize: Callable[[np.ndarray], np.ndarray] | None = None,
        step_weight: Callable[[np.ndarray], np.ndarray] | None = None,
        **options: Any,
    ) -> None:
        self.demo = np.asarray(demo)
        self.distance = distance
        self.method = method
        self.scale = float(scale)
        self.featurize = featurize
        self.step_weight = step_weight
        self.options = options
        sequence_reward(np.zeros((2, len(self.demo))), method, **options)  # fail fast on options

    def __call__(self, frames: np.ndarray) -> np.ndarray:
        """frames (B, T, ...) -> rewards (B, T) float64."""
        learner = np.asarray(frames)
        if self.featurize is not None:
            learner = self.featurize(learner)
        cost = self.distance(learner, self.demo)
        rewards = sequence_reward(cost.astype(np.float64), self.method, **self.options)
        if self.step_weight is not None:
            rewards = rewards * self.step_weight(learner)
        return self.scale * rewards


class EpisodeRewardQueue:
    """Rewards of finished episodes, first in first out, one queue per env."""

    def __init__(self, n_envs: int) -> None:
        self.n_envs = n_envs
        self._queues: list[deque[np.ndarray]] = [deque() for _ in range(n_envs)]
        self.seconds = 0.0  # time spent computing rewards, for the compute report

    def push(self, env_index: int, rewards: np.ndarray) -> None:
        self._queues[env_index].append(np.asarray(rewards, dtype=np.float64))

    def pop(self, env_index: int, length: int) -> np.ndarray:
        queue = self._queues[env_index]
        if not queue:
            raise RuntimeError(
                f"env {env_index} finished an episode in the buffer but no sequence reward was "
                "computed for it; wrap the training env with EpisodeRewardVecEnv using this queue."
            )
        rewards = queue.popleft()
        if len(rewards) != length:
            raise RuntimeError(
                f"env {env_index}: the buffer holds an episode of {length} steps but its reward "
                f"has {len(rewards)}; the buffer and the reward wrapper are out of step."
            )
        return rewards

    def pending(self) -> int:
        return sum(len(q) for q in self._queues)


class EpisodeRewardVecEnv(VecEnvWrapper):
    """Records frames and scores each finished episode with a :class:`SequenceReward`.

    Args:
        venv: the training VecEnv.
        reward_fn: frames (B, T, ...) -> rewards (B, T).
        queue: where finished episodes' rewards go for the buffer; a new one by default.
        frame_key: the ``info`` entry holding the learner frame after each step.
    """

    def __init__(
        self,
        venv: VecEnv,
        reward_fn: Callable[[np.ndarray], np.ndarray],
        queue: EpisodeRewardQueue | None = None,
        frame_key: str = "frame",
    ) -> None:
        super().__init__(venv)
        self.reward_fn = reward_fn
        self.queue = queue or EpisodeRewardQueue(venv.num_envs)
        if self.queue.n_envs != venv.num_envs:
            raise ValueError(f"queue has {self.queue.n_envs} envs, the VecEnv {venv.num_envs}.")
        self.frame_key = frame_key
        self._frames: list[list[Any]] = [[] for _ in range(venv.num_envs)]

    def reset(self) -> np.ndarray:
        self._frames = [[] for _ in range(self.num_envs)]
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            if self.frame_key not in info:
                raise KeyError(
                    f"env {i} returned no info[{self.frame_key!r}]; the env (or a wrapper) must "
                    "put the learner frame of each step there."
                )
            self._frames[i].append(np.asarray(info[self.frame_key]))
        finished = np.flatnonzero(dones)
        if len(finished):
            start = time.perf_counter()
            by_length: dict[int, list[int]] = {}
            for i in finished:
                by_length.setdefault(len(self._frames[i]), []).append(int(i))
            for group in by_length.values():  # one batched reward call per episode length
                batch = np.stack([np.stack(self._frames[i]) for i in group])
                episode_rewards = self.reward_fn(batch)
                for i, r in zip(group, episode_rewards, strict=True):
                    self.queue.push(i, r)
                    infos[i]["sequence_rewards"] = r
                    infos[i]["sequence_return"] = float(r.sum())
                    self._frames[i] = []
            self.queue.seconds += time.perf_counter() - start
        return obs, rewards, dones, infos


class SequenceRolloutBuffer(RolloutBuffer):
    """A :class:`RolloutBuffer` that adds episode-end rewards before returns are computed.

    Needs every episode in a rollout to start inside it and to finish by its end (fixed-length
    episodes with ``n_steps`` a multiple of the episode length); anything else would learn from
    steps whose reward is not known yet, and raises.

    Extra args:
        episode_rewards: the :class:`EpisodeRewardQueue` of the env's :class:`EpisodeRewardVecEnv`.
    """

    def __init__(self, *args: Any, episode_rewards: EpisodeRewardQueue, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.episode_rewards = episode_rewards

    def compute_returns_and_advantage(self, last_values: Any, dones: np.ndarray) -> None:
        self.add_episode_rewards(np.asarray(dones, dtype=bool))
        super().compute_returns_and_advantage(last_values, dones)

    def add_episode_rewards(self, last_dones: np.ndarray) -> None:
        for env in range(self.n_envs):
            starts = np.flatnonzero(self.episode_starts[:, env])
            if len(starts) == 0 or starts[0] != 0 or not last_dones[env]:
                raise RuntimeError(
                    f"env {env}: an episode crosses the rollout boundary (n_steps="
                    f"{self.buffer_size}); set n_steps to a multiple of the episode length so "
                    "every reward is known before PPO learns from it."
                )
            ends = [*starts[1:], self.buffer_size]
            for start, end in zip(starts, ends, strict=True):
                self.rewards[start:end, env] += self.episode_rewards.pop(env, end - start)


class SequenceReplayBuffer(ReplayBuffer):
    """A :class:`ReplayBuffer` that adds episode-end rewards and samples only finished episodes.

    The transitions of each env's running episode are remembered by position (wrap-around
    included); when its last transition arrives, the episode's rewards are added to all of them.
    Until then they are invisible to :meth:`sample`.

    Extra args:
        episode_rewards: the :class:`EpisodeRewardQueue` of the env's :class:`EpisodeRewardVecEnv`.
    """

    def __init__(self, *args: Any, episode_rewards: EpisodeRewardQueue, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.optimize_memory_usage:
            raise ValueError("SequenceReplayBuffer does not support optimize_memory_usage=True.")
        self.episode_rewards = episode_rewards
        self.labelled = np.zeros((self.buffer_size, self.n_envs), dtype=bool)
        self._running: list[list[int]] = [[] for _ in range(self.n_envs)]

    def add(self, obs, next_obs, action, reward, done, infos) -> None:  # type: ignore[override]
        pos = self.pos
        super().add(obs, next_obs, action, reward, done, infos)
        self.labelled[pos, :] = False
        for env in range(self.n_envs):
            running = self._running[env]
            if running and running[0] == pos:
                raise RuntimeError(
                    f"env {env}: an episode is longer than the replay buffer ({self.buffer_size}); "
                    "increase buffer_size."
                )
            running.append(pos)
            if done[env]:
                rewards = self.episode_rewards.pop(env, len(running))
                self.rewards[running, env] += rewards
                self.labelled[running, env] = True
                self._running[env] = []

    def sample(self, batch_size: int, env: Any = None) -> ReplayBufferSamples:
        upper = self.buffer_size if self.full else self.pos
        if not self.labelled[:upper].any():
            raise RuntimeError(
                "no finished episode in the replay buffer yet; raise learning_starts."
            )
        positions = np.random.randint(0, upper, size=batch_size)
        envs = np.random.randint(0, self.n_envs, size=batch_size)
        for _ in range(1000):  # unfinished episodes are a small share: rejection is cheap
            pending = ~self.labelled[positions, envs]
            if not pending.any():
                break
            positions[pending] = np.random.randint(0, upper, size=int(pending.sum()))
            envs[pending] = np.random.randint(0, self.n_envs, size=int(pending.sum()))
        else:
            raise RuntimeError("could not sample finished transitions; raise learning_starts.")
        return self._samples_at(positions, envs, env)

    def _samples_at(self, positions: np.ndarray, envs: np.ndarray, env: Any) -> ReplayBufferSamples:
        data = (
            self._normalize_obs(self.observations[positions, envs, :], env),
            self.actions[positions, envs, :],
            self._normalize_obs(self.next_observations[positions, envs, :], env),
            (self.dones[positions, envs] * (1 - self.timeouts[positions, envs])).reshape(-1, 1),
            self._normalize_reward(self.rewards[positions, envs].reshape(-1, 1), env),
        )
        return ReplayBufferSamples(*tuple(map(self.to_torch, data)))
