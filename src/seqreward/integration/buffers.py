"""SB3 buffers that add each transition's episode-end reward, looked up by its episode id:
:class:`SequenceRolloutBuffer` (PPO, A2C) before returns are computed, and
:class:`SequenceReplayBuffer` (SAC, TD3, DQN, CrossQ) when the episode's last step arrives,
sampling only transitions whose episode has its reward.

The replay buffer samples from numpy's global RNG, as SB3's own buffers do: ``set_random_seed``
seeds it, so runs stay reproducible (hence the ``noqa: NPY002`` marks)."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer, RolloutBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from seqreward.integration.ledger import EpisodeRewardLedger
from seqreward.integration.normalisers import refuse_reward_normaliser


class SequenceRolloutBuffer(RolloutBuffer):
    """A :class:`RolloutBuffer` that adds episode-end rewards before returns are computed.

    Every stored step is tagged with its (episode id, step) from the ledger; before returns and
    advantages, each step gets its own episode's reward at that step. Every episode in a
    rollout must end by the rollout's end (its reward is not known before): with fixed-length
    episodes, ``n_steps`` a multiple of the episode length; anything else raises. An episode
    that began before the rollout (after an early stop) is fine: its stored steps get their
    own rewards.

    Extra args:
        episode_rewards: the :class:`EpisodeRewardLedger` of the env's
            :class:`EpisodeRewardVecEnv`.
    """

    def __init__(self, *args: Any, episode_rewards: EpisodeRewardLedger, **kwargs: Any) -> None:
        self.episode_rewards = episode_rewards
        super().__init__(*args, **kwargs)

    def reset(self) -> None:
        super().reset()
        self.episode_ids = np.full((self.buffer_size, self.n_envs), -1, dtype=np.int64)
        self.episode_steps = np.full((self.buffer_size, self.n_envs), -1, dtype=np.int64)

    def add(self, *args: Any, **kwargs: Any) -> None:
        pos = self.pos
        super().add(*args, **kwargs)
        self.episode_ids[pos] = self.episode_rewards.step_ids
        self.episode_steps[pos] = self.episode_rewards.step_index

    def compute_returns_and_advantage(self, last_values: Any, dones: np.ndarray) -> None:
        self.add_episode_rewards()
        super().compute_returns_and_advantage(last_values, dones)

    def add_episode_rewards(self) -> None:
        for env in range(self.n_envs):
            ids = self.episode_ids[: self.pos, env]
            if (ids < 0).any():
                raise RuntimeError(
                    f"env {env}: a step has no episode id; wrap the training env with "
                    "EpisodeRewardVecEnv and pass its ledger as episode_rewards."
                )
            for episode_id in dict.fromkeys(ids.tolist()):
                rows = np.flatnonzero(ids == episode_id)
                rewards = self.episode_rewards.take(env, episode_id)
                if rewards is None:
                    raise RuntimeError(
                        f"env {env}: an episode is still running at the end of the rollout "
                        f"(n_steps={self.buffer_size}), so its sequence reward is unknown; every "
                        "episode must end inside its rollout: set n_steps to a multiple of the "
                        "episode length, or use an off-policy algorithm with SequenceReplayBuffer."
                    )
                self.rewards[rows, env] += rewards[self.episode_steps[rows, env]]


class SequenceReplayBuffer(ReplayBuffer):
    """A :class:`ReplayBuffer` that adds episode-end rewards and samples only labelled steps.

    Each stored transition is tagged with its ``info["episode_id"]`` and ``info["episode_step"]``;
    when an episode's last step arrives, every stored step of it gets its reward. Until then
    they are invisible to :meth:`sample`. An episode whose last step never arrives (early stop,
    then ``reset()``) stays invisible and is overwritten in time.

    Extra args:
        episode_rewards: the :class:`EpisodeRewardLedger` of the env's
            :class:`EpisodeRewardVecEnv`. After loading a pickled buffer, :meth:`attach` one.
        n_steps, gamma: ``n_steps`` > 1 samples n-step returns, as SB3's
            ``NStepReplayBuffer`` does: the discounted rewards of the next ``n_steps`` steps of
            the same episode (fewer where it ends first), the observation after the last of
            them, and ``gamma`` to the power of the steps summed as the sample's discount. A
            sampled step's episode has ended in the buffer (it is labelled), so its window never
            reaches the write position.
    """

    def __init__(
        self,
        *args: Any,
        episode_rewards: EpisodeRewardLedger,
        n_steps: int = 1,
        gamma: float = 0.99,
        **kwargs: Any,
    ) -> None:
        super().__init__(*args, **kwargs)
        if self.optimize_memory_usage:
            raise ValueError("SequenceReplayBuffer does not support optimize_memory_usage=True.")
        if int(n_steps) < 1:
            raise ValueError(f"n_steps must be >= 1 (1: one-step returns), got {n_steps}.")
        if not 0 < gamma <= 1:
            raise ValueError(f"gamma must be in (0, 1], got {gamma}.")
        self.n_steps, self.gamma = int(n_steps), float(gamma)
        # float64 observations are kept as float32: the networks read float32 anyway, and half
        # the bytes make sampling ~8x cheaper (np.zeros pages are not touched before use).
        for name in ("observations", "next_observations"):
            if getattr(self, name).dtype == np.float64:
                setattr(self, name, np.zeros(getattr(self, name).shape, dtype=np.float32))
        self.labelled = np.zeros((self.buffer_size, self.n_envs), dtype=bool)
        self.attach(episode_rewards)

    def attach(self, episode_rewards: EpisodeRewardLedger) -> None:
        """Use ``episode_rewards`` from now on; episodes still running in the buffer (from
        another ledger's ids) are abandoned: they stay unlabelled."""
        self.episode_rewards = episode_rewards
        self._running_id = np.full(self.n_envs, -1, dtype=np.int64)
        self._running: list[list[tuple[int, int]]] = [[] for _ in range(self.n_envs)]

    def empty(self, episode_rewards: EpisodeRewardLedger) -> None:
        """Forget every stored transition (a run that switches its reward starts a fresh
        buffer), keeping the capacity; ``episode_rewards`` labels the episodes from now on."""
        self.reset()
        self.labelled[:] = False
        self.attach(episode_rewards)

    def grow(self, buffer_size: int) -> None:
        """Enlarge the capacity to ``buffer_size`` transitions (all envs together), keeping every
        stored transition, its label and the running episodes; the oldest come first. A size
        not larger than today's changes nothing (e.g. a run resumed with a larger step budget
        whose replay rule is ``min(1e6, steps)``)."""
        per_env = max(int(buffer_size) // self.n_envs, 1)
        if per_env <= self.buffer_size:
            return
        if self.full:
            order = np.r_[self.pos : self.buffer_size, 0 : self.pos]
        else:
            order = np.arange(self.pos)
        names = ("observations", "next_observations", "actions", "rewards", "dones")
        for name in (*names, "timeouts", "labelled"):
            old = getattr(self, name)
            new = np.zeros((per_env, *old.shape[1:]), dtype=old.dtype)
            new[: len(order)] = old[order]
            setattr(self, name, new)
        where = np.empty(self.buffer_size, dtype=np.int64)
        where[order] = np.arange(len(order))
        self._running = [[(int(where[p]), t) for p, t in run] for run in self._running]
        self.buffer_size, self.pos, self.full = per_env, len(order) % per_env, False

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["episode_rewards"] = None  # ids are only meaningful to the live ledger
        return state

    def add(self, obs, next_obs, action, reward, done, infos) -> None:  # type: ignore[override]
        if self.episode_rewards is None:
            raise RuntimeError("call attach(ledger) on a loaded SequenceReplayBuffer first.")
        pos = self.pos
        super().add(obs, next_obs, action, reward, done, infos)
        self.labelled[pos, :] = False
        for env in range(self.n_envs):
            info = infos[env]
            if "episode_id" not in info:
                raise RuntimeError(
                    f"env {env}: the transition has no info['episode_id']; wrap the training env "
                    "with EpisodeRewardVecEnv and pass its ledger as episode_rewards."
                )
            episode_id = int(info["episode_id"])
            if episode_id != self._running_id[env]:  # the previous episode's end never came
                self._finish(env)
                self._running_id[env] = episode_id
            running = self._running[env]
            if running and running[0][0] == pos:
                raise RuntimeError(
                    f"env {env}: an episode is longer than the replay buffer ({self.buffer_size}); "
                    "increase buffer_size."
                )
            running.append((pos, int(info["episode_step"])))
            if done[env]:
                if not self._finish(env):
                    raise RuntimeError(
                        f"env {env} finished an episode in the buffer but no sequence reward was "
                        "computed for it; wrap the training env with EpisodeRewardVecEnv and "
                        "pass its ledger as episode_rewards."
                    )
                self._running_id[env] = -1

    def _finish(self, env: int) -> bool:
        """Label the env's running episode if its reward exists; forget it either way."""
        running, self._running[env] = self._running[env], []
        if not running:
            return True
        rewards = self.episode_rewards.take(env, int(self._running_id[env]))
        if rewards is None:
            return False
        positions, steps = (np.array(v) for v in zip(*running, strict=True))
        self.rewards[positions, env] += rewards[steps]
        self.labelled[positions, env] = True
        return True

    def sample(self, batch_size: int, env: Any = None) -> ReplayBufferSamples:
        refuse_reward_normaliser(env)
        upper = self.buffer_size if self.full else self.pos
        if not self.labelled[:upper].any():
            raise RuntimeError(
                "no finished episode in the replay buffer yet; raise learning_starts."
            )
        positions = np.random.randint(0, upper, size=batch_size)  # noqa: NPY002
        envs = np.random.randint(0, self.n_envs, size=batch_size)  # noqa: NPY002
        for _ in range(1000):  # unfinished episodes are a small share: rejection is cheap
            pending = ~self.labelled[positions, envs]
            if not pending.any():
                break
            positions[pending] = np.random.randint(0, upper, size=int(pending.sum()))  # noqa: NPY002
            envs[pending] = np.random.randint(0, self.n_envs, size=int(pending.sum()))  # noqa: NPY002
        else:
            raise RuntimeError("could not sample finished transitions; raise learning_starts.")
        return self._samples_at(positions, envs, env)

    def _samples_at(self, positions: np.ndarray, envs: np.ndarray, env: Any) -> ReplayBufferSamples:
        if getattr(self, "n_steps", 1) > 1:  # buffers pickled before n-step returns have none
            return self._n_step_samples_at(positions, envs, env)
        data = (
            self._normalize_obs(self.observations[positions, envs, :], env),
            self.actions[positions, envs, :],
            self._normalize_obs(self.next_observations[positions, envs, :], env),
            (self.dones[positions, envs] * (1 - self.timeouts[positions, envs])).reshape(-1, 1),
            self._normalize_reward(self.rewards[positions, envs].reshape(-1, 1), env),
        )
        # fancy indexing made fresh arrays already: no second copy into torch
        return ReplayBufferSamples(*(self.to_torch(array, copy=False) for array in data))

    def _n_step_samples_at(
        self, positions: np.ndarray, envs: np.ndarray, env: Any
    ) -> ReplayBufferSamples:
        """(B,) positions and envs of labelled steps -> their n-step samples (SB3's arithmetic,
        float32 discounts, so a window equals ``NStepReplayBuffer``'s to the bit)."""
        n = self.n_steps
        window = (positions[:, None] + np.arange(n)) % self.buffer_size  # (B, n)
        column = envs[:, None]
        ends = np.logical_or(self.dones[window, column], self.timeouts[window, column])
        last = np.where(ends.any(axis=1), ends.argmax(axis=1), n - 1)  # (B,) inclusive
        mask = np.arange(n)[None, :] <= last[:, None]
        rewards = self._normalize_reward(self.rewards[window, column], env)
        powers = self.gamma ** np.arange(n, dtype=np.float32)[None, :]
        returns = (rewards * powers * mask).sum(axis=1, keepdims=True)
        discounts = self.gamma ** mask.sum(axis=1, keepdims=True).astype(np.float32)
        final = (positions + last) % self.buffer_size
        data = (
            self._normalize_obs(self.observations[positions, envs, :], env),
            self.actions[positions, envs, :],
            self._normalize_obs(self.next_observations[final, envs, :], env),
            (self.dones[final, envs] * (1 - self.timeouts[final, envs])).reshape(-1, 1),
            returns,
            discounts,
        )
        return ReplayBufferSamples(*(self.to_torch(array, copy=False) for array in data))
