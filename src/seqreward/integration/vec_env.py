"""The VecEnv wrapper :class:`EpisodeRewardVecEnv`: gives every episode an id, records each
step's learner frame, and scores finished episodes into an
:class:`~seqreward.integration.ledger.EpisodeRewardLedger`."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from seqreward.errors import UsageError
from seqreward.integration.ledger import EpisodeRewardLedger
from seqreward.integration.normalisers import NORMALISER_FIX, reward_normaliser_below
from seqreward.integration.scoring import OPEN_END_METHODS, SequenceReward

FrameKey = str | Callable[[Any, dict[str, Any]], Any] | None

TRUNCATION = ("complete", "open-end")


class EpisodeRewardVecEnv(VecEnvWrapper):
    """Gives every episode an id, records frames and scores each finished episode.

    Args:
        venv: the training VecEnv.
        reward_fn: ``frames (B, T, ...) -> rewards (B, T)``; with ``truncation="open-end"`` it
            must take ``open_end=True`` (a :class:`SequenceReward` with a DTW method does).
            None: no sequence reward (every episode's is 0), the env's own reward alone.
        ledger: where finished episodes' rewards go for the buffer; a new one by default.
        frame_key: where each step's learner frame comes from; the frames of an episode's T steps
            are stacked into the (T, ...) rows ``reward_fn`` receives. The frame of a step is
            always the state *after* it, the episode's last step included:

            * a str (default ``"frame"``): the entry ``info[frame_key]`` the env (or a
              gymnasium wrapper) puts in each step's info.
            * a callable ``(obs, info) -> frame``: called per env and step with that env's
              observation after the step (unbatched: the observation space's shape; a dict
              or tuple of arrays for Dict or Tuple spaces) and its info dict. At an episode's
              end ``obs`` is ``info["terminal_observation"]``, the finished episode's last
              observation, not the next episode's reset observation the VecEnv returns.
            * None: the observation after the step is the frame, (T, *observation_shape) per
              episode: plain gymnasium envs (e.g. Pendulum-v1's (3,) states) need no wrapper.
              The observation as this wrapper receives it: normalised when a VecNormalize
              sits below. Not for Dict or Tuple observation spaces (pass a callable).
        truncation: what an episode cut by a time limit (``info["TimeLimit.truncated"]``) is
            matched against. ``"complete"`` (default): the whole demonstration, like an episode
            that terminated: right when the time limit is the task's length (the demo should be
            finished by then). ``"open-end"``: a prefix of the demonstration, ending wherever
            the episode's best alignment ends: for time limits that can cut the task short.
        env_reward_weight: the weight (>= 0) of the env's own reward in the reward the learner
            trains on (its reward + the sequence reward): 1 (default) keeps it as the env
            returns it, 0 drops it (pure imitation).

    Attributes:
        sequence_returns: the sequence return (sum of its rewards) of every finished episode,
            in the order they finished: a quick look at whether the learner follows the demo.
    """

    def __init__(
        self,
        venv: VecEnv,
        reward_fn: Callable[..., np.ndarray] | None,
        ledger: EpisodeRewardLedger | None = None,
        frame_key: FrameKey = "frame",
        truncation: str = "complete",
        env_reward_weight: float = 1.0,
    ) -> None:
        super().__init__(venv)
        if isinstance(env_reward_weight, bool) or not float(env_reward_weight) >= 0:
            raise ValueError(
                f"env_reward_weight must be a number >= 0 (0: pure imitation, 1: the env's "
                f"reward as it is), got {env_reward_weight!r}."
            )
        self.env_reward_weight = float(env_reward_weight)
        _check_frame_key(frame_key, venv.observation_space)
        normaliser = reward_normaliser_below(venv)
        if normaliser is not None:
            raise ValueError(NORMALISER_FIX.format(name=normaliser))
        if truncation not in TRUNCATION:
            raise ValueError(
                f"truncation must be one of {', '.join(TRUNCATION)}, got {truncation!r}."
            )
        if (
            truncation == "open-end"
            and isinstance(reward_fn, SequenceReward)
            and not reward_fn.supports_open_end
        ):
            raise ValueError(
                f"truncation='open-end' needs a DTW method ({', '.join(OPEN_END_METHODS)}), "
                f"the reward uses {reward_fn.method!r}; use truncation='complete'."
            )
        self.reward_fn = reward_fn
        self.ledger = ledger or EpisodeRewardLedger(venv.num_envs)
        if self.ledger.n_envs != venv.num_envs:
            raise ValueError(f"ledger has {self.ledger.n_envs} envs, the VecEnv {venv.num_envs}.")
        self.frame_key = frame_key
        self.truncation = truncation
        self._frames: list[list[Any]] = [[] for _ in range(venv.num_envs)]
        self._frame_checked = False
        self.sequence_returns: list[float] = []  # each finished episode's, in finishing order

    def reset(self) -> np.ndarray:
        self._frames = [[] for _ in range(self.num_envs)]
        self.ledger.restart()
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        ledger = self.ledger
        for i, info in enumerate(infos):
            self._frames[i].append(self._frame(i, obs, bool(dones[i]), info))
            if not self._frame_checked:
                self._check_first_frame(self._frames[i][-1])
            ledger.step_ids[i] = ledger.running[i]
            ledger.step_index[i] = len(self._frames[i]) - 1
            info["episode_id"] = int(ledger.step_ids[i])
            info["episode_step"] = int(ledger.step_index[i])
        finished = np.flatnonzero(dones)
        if len(finished):
            start = time.perf_counter()
            groups: dict[tuple[int, bool], list[int]] = {}
            for i in finished:
                open_end = self.truncation == "open-end" and bool(
                    infos[i].get("TimeLimit.truncated", False)
                )
                groups.setdefault((len(self._frames[i]), open_end), []).append(int(i))
            for (_, open_end), group in groups.items():  # one batched call per length and kind
                batch = np.stack([np.stack(self._frames[i]) for i in group])
                if self.reward_fn is None:  # the env's own reward alone
                    scored = np.zeros(batch.shape[:2])
                elif open_end:
                    scored = self.reward_fn(batch, open_end=True)
                else:
                    scored = self.reward_fn(batch)
                for i, r in zip(group, scored, strict=True):
                    ledger.record(i, ledger.running[i], r)
                    ledger.start_episode(i)
                    infos[i]["sequence_rewards"] = r
                    infos[i]["sequence_return"] = float(r.sum())
                    self.sequence_returns.append(float(r.sum()))
                    self._frames[i] = []
            ledger.seconds += time.perf_counter() - start
        if self.env_reward_weight != 1.0:
            rewards = np.asarray(rewards)
            rewards = (rewards * self.env_reward_weight).astype(rewards.dtype)
        return obs, rewards, dones, infos

    def _check_first_frame(self, frame: Any) -> None:
        """The first learner frame against the demo's frames (a :class:`SequenceReward`'s):
        a shape that cannot match is an error now, not at the first episode's end."""
        self._frame_checked = True
        reward = self.reward_fn
        if not isinstance(reward, SequenceReward):
            return
        key = self.frame_key
        source = (
            "the observation (frame_key=None)"
            if key is None
            else f"info[{key!r}]"
            if isinstance(key, str)
            else "frame_key(obs, info)"
        )
        shape = np.shape(frame)
        seen = f"the learner's frame, {source}, has shape {shape}"
        if reward.featurize is not None:
            shape = np.shape(reward.featurize(np.asarray(frame)[None, None]))[2:]
            seen += f" ({shape} after featurize)"
        if shape != reward.demo.shape[1:]:
            raise UsageError(
                f"{seen}, but the demo's frames have shape {reward.demo.shape[1:]} (demo "
                f"{reward.demo.shape}); record the demo as the same frames, or pass a frame_key "
                "that computes them from (obs, info)."
            )

    def _frame(self, env: int, obs: Any, done: bool, info: dict[str, Any]) -> np.ndarray:
        """The learner frame of env ``env``'s step: the state after it (see ``frame_key``)."""
        key = self.frame_key
        if isinstance(key, str):
            if key not in info:
                raise KeyError(
                    f"env {env} returned no info[{key!r}]; the env (or a wrapper) must put the "
                    "learner frame of each step there, or pass frame_key=None (the observation "
                    "is the frame) or frame_key=lambda obs, info: ... (computed from them)."
                )
            return np.asarray(info[key])
        if done:  # obs is already the next episode's reset observation
            if "terminal_observation" not in info:
                raise KeyError(
                    f"env {env} ended an episode without info['terminal_observation'], so the "
                    "observation after its last step is unknown; SB3's VecEnvs put it there: "
                    "use DummyVecEnv or SubprocVecEnv, or put the frame in info and pass its "
                    "key as frame_key."
                )
            observation = info["terminal_observation"]
        else:
            observation = _env_observation(obs, env)
        if key is None:
            return np.array(observation)
        return np.array(key(observation, info))


def _env_observation(obs: Any, env: int) -> Any:
    """Env ``env``'s row of a VecEnv observation (an array, or a dict or tuple of arrays)."""
    if isinstance(obs, dict):
        return {name: value[env] for name, value in obs.items()}
    if isinstance(obs, tuple):
        return tuple(value[env] for value in obs)
    return obs[env]


def _check_frame_key(frame_key: Any, observation_space: Any) -> None:
    from gymnasium import spaces

    if frame_key is not None and not isinstance(frame_key, str) and not callable(frame_key):
        raise TypeError(
            "frame_key must be a str (the info entry holding each step's learner frame), a "
            "callable (obs, info) -> frame, or None (the observation is the frame); got "
            f"{type(frame_key).__name__} {frame_key!r}."
        )
    if frame_key is None and isinstance(observation_space, (spaces.Dict, spaces.Tuple)):
        raise TypeError(
            f"frame_key=None makes the observation the frame, but the observation space is a "
            f"{type(observation_space).__name__}, which does not stack into frame arrays; pass "
            "a callable picking the frame, e.g. frame_key=lambda obs, info: obs['state']."
        )
