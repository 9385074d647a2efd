"""The ledger between the VecEnv wrapper and the buffers: every env's running episode id, and
the rewards of finished episodes filed by id until a buffer claims them."""

from __future__ import annotations

import numpy as np


class EpisodeRewardLedger:
    """Episode ids of every env and the rewards of finished episodes, filed by id.

    Attributes:
        n_envs: number of envs.
        running: (n_envs,) id of each env's running episode.
        step_ids, step_index: (n_envs,) the (episode id, step within it) of each env's latest
            step; -1 before the first step.
        seconds: time spent computing rewards, for the compute report.
    """

    def __init__(self, n_envs: int) -> None:
        self.n_envs = n_envs
        self._next_id = 0
        self.running = np.zeros(n_envs, dtype=np.int64)
        self.step_ids = np.full(n_envs, -1, dtype=np.int64)
        self.step_index = np.full(n_envs, -1, dtype=np.int64)
        self._rewards: dict[int, tuple[int, np.ndarray]] = {}
        self.seconds = 0.0
        self.restart()

    def restart(self) -> None:
        """Every env starts a new episode; rewards no buffer has claimed are dropped."""
        for env in range(self.n_envs):
            self.start_episode(env)
        self._rewards.clear()
        self.step_ids[:] = -1
        self.step_index[:] = -1

    def start_episode(self, env: int) -> int:
        self.running[env] = self._next_id
        self._next_id += 1
        return int(self.running[env])

    def record(self, env: int, episode_id: int, rewards: np.ndarray) -> None:
        self._rewards[int(episode_id)] = (env, np.asarray(rewards, dtype=np.float64))

    def take(self, env: int, episode_id: int) -> np.ndarray | None:
        """The rewards (T,) of a finished episode, removed from the ledger, or None while it runs.

        Rewards of the same env's older episodes are dropped: buffers claim each env's episodes
        in order, so nothing will ask for them.
        """
        entry = self._rewards.pop(int(episode_id), None)
        if entry is None:
            return None
        owner, rewards = entry
        if owner != env:
            raise RuntimeError(f"episode {episode_id} belongs to env {owner}, not env {env}.")
        for stale in [k for k, (e, _) in self._rewards.items() if e == env and k < episode_id]:
            del self._rewards[stale]
        return rewards

    def pending(self) -> int:
        """Number of finished episodes whose rewards no buffer has claimed yet."""
        return len(self._rewards)
