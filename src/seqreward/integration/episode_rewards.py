"""Episode-end sequence rewards inside Stable-Baselines3, through its extension points.

A sequence reward needs the whole episode, so it cannot be returned by ``env.step``. Three
pieces cooperate, for any gymnasium env and any demonstration:

* :class:`SequenceReward` turns a batch of episodes' frames (B, T, ...) into rewards (B, T):
  a caller-supplied distance -> cost (B, T, M) -> :func:`seqreward.sequence_reward`.
* :class:`EpisodeRewardVecEnv` gives every episode an id, records each env's frame after every
  step (``info[frame_key]``, a function of the observation and info, or the observation itself)
  and tags the step's ``info`` with
  ``episode_id`` and ``episode_step``; when episodes end it scores them in one batched call and
  files the rewards under their episode's id in an :class:`EpisodeRewardLedger` (and puts them in
  ``info["sequence_rewards"]``). The reward it returns per step is the env's own reward only,
  times ``env_reward_weight`` (1: as the env returns it; 0: pure imitation).
* The buffers record the (episode id, step) of every transition they store and *add* the
  episode's reward for that step, looked up by id, before anything learns from it:
  :class:`SequenceRolloutBuffer` (PPO, A2C) in ``compute_returns_and_advantage``;
  :class:`SequenceReplayBuffer` (SAC, TD3, DQN, SBX's CrossQ, which uses SB3's replay buffer)
  when the episode's last step arrives, and ``sample`` never returns a transition without its
  episode's reward.

Guarantees. A transition is trained on only with the reward of its own episode at its own step:
pairing is by identity, never by order, so an early stop, a second ``learn()``, episodes of
different lengths ending at different steps, and buffer wrap-around cannot shift rewards between
episodes. ``reset()`` (which every ``learn(reset_num_timesteps=True)`` calls) starts new ids and
drops every reward no buffer has claimed. Transitions of an episode that never ends inside the
buffer (its last step was lost to an early stop and the env was reset) are never sampled.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer, RolloutBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize

from seqreward.errors import UsageError
from seqreward.rewards import sequence_reward

Distance = Callable[[np.ndarray, np.ndarray], np.ndarray]
FrameKey = str | Callable[[Any, dict[str, Any]], Any] | None

TRUNCATION = ("complete", "open-end")
OPEN_END_METHODS = ("dtw", "sdtw", "dtw+", "sdtw+")
FIRST_EPISODE_EPS = 1e-5  # the releases' guard in 10 / (|first episode's return| + 1e-5)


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
        first_episode_scale: None (default) or a target ``c``: the ORCA and TemporalOT
            releases' scaling (``c = 10`` there). The first episode this object scores fixes
            ``episode_scale = c / (|sum of its rewards| + 1e-5)`` (with several episodes in the
            first call: the first of the batch), and every reward, that episode's included, is
            multiplied by it from then on; ``scale`` applies on top. Stateful: a resumed run
            must restore :attr:`episode_scale`.
        demo_name: what the demonstration is called in error messages (e.g. its file).
        **options: passed to :func:`seqreward.sequence_reward`; a temperature given as
            ``"auto"`` (``gamma``, ``tau``, ``eps``) is a multiple of this demo's cost scale
            (:func:`seqreward.distance.demo_cost_scale`, computed here once).

    Raises:
        UsageError: on construction, for a demo that is empty, not (M, ...) frames, holds NaN
            or inf (naming the frames), or that ``distance`` cannot compare with itself (its
            frames are not of the rank the distance reads); and for an unknown method or option.
    """

    def __init__(
        self,
        demo: np.ndarray,
        distance: Distance,
        method: str = "sdtw+",
        scale: float = 1.0,
        featurize: Callable[[np.ndarray], np.ndarray] | None = None,
        step_weight: Callable[[np.ndarray], np.ndarray] | None = None,
        first_episode_scale: float | None = None,
        demo_name: str = "demo",
        **options: Any,
    ) -> None:
        self.demo = check_demo(demo, distance, demo_name)
        self.distance = distance
        self.method = method
        self.scale = float(scale)
        self.featurize = featurize
        self.step_weight = step_weight
        if first_episode_scale is not None and not first_episode_scale > 0:
            raise ValueError(
                f"first_episode_scale must be a positive target (10 in the releases) or None, "
                f"got {first_episode_scale!r}."
            )
        self.first_episode_scale = first_episode_scale
        self.episode_scale: float | None = None
        auto = [k for k, v in options.items() if isinstance(v, str) and v == "auto"]
        if auto and options.get("cost_scale") is None:  # gamma="auto" etc.: the demo's scale
            from seqreward.distance import demo_cost_scale

            try:
                options["cost_scale"] = demo_cost_scale(self.demo, distance)
            except ValueError as error:
                raise UsageError(f"{', '.join(auto)}='auto': {error}") from error
        self.options = options
        try:  # fail fast on the method and its options: the user's input
            sequence_reward(np.zeros((2, len(self.demo))), method, **options)
        except ValueError as error:
            raise UsageError(str(error)) from error

    @property
    def supports_open_end(self) -> bool:
        return self.method in OPEN_END_METHODS

    def __call__(self, frames: np.ndarray, open_end: bool = False) -> np.ndarray:
        """frames (B, T, ...) -> rewards (B, T) float64.

        ``open_end=True`` aligns each episode with a *prefix* of the demonstration (the
        alignment path may end at any demo frame): for episodes cut by a time limit before the
        demonstration could be finished. DTW and soft-DTW methods only.
        """
        learner = np.asarray(frames)
        if self.featurize is not None:
            learner = self.featurize(learner)
        cost = self.distance(learner, self.demo)
        options = dict(self.options)
        if open_end:
            if not self.supports_open_end:
                raise ValueError(
                    f"open-end alignment needs a DTW method ({', '.join(OPEN_END_METHODS)}), "
                    f"not {self.method!r}; use truncation='complete'."
                )
            options["open_end"] = True
        rewards = sequence_reward(cost.astype(np.float64), self.method, **options)
        if self.step_weight is not None:
            rewards = rewards * self.step_weight(learner)
        if self.first_episode_scale is not None:
            if self.episode_scale is None:
                first = abs(float(np.sum(rewards[0])))
                self.episode_scale = self.first_episode_scale / (first + FIRST_EPISODE_EPS)
            rewards = rewards * self.episode_scale
        return self.scale * rewards


def _listed(indices: np.ndarray, limit: int = 8) -> str:
    shown = ", ".join(str(int(i)) for i in indices[:limit])
    return shown + (f" and {len(indices) - limit} more" if len(indices) > limit else "")


def check_demo(demo: Any, distance: Distance, name: str = "demo") -> np.ndarray:
    """``demo`` as an array of (M, ...) frames that ``distance`` compares, or a UsageError in
    the demo's own shapes: empty, a rank below 2, a non-numeric dtype, NaN or inf frames (their
    indices), or a distance that cannot compare the demo's first frame with the demo
    (``distance(demo[None, :1], demo)`` must give finite (1, 1, M) costs)."""
    array = np.asarray(demo)
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.number) or array.dtype == np.bool_
    ):
        raise UsageError(f"{name} must be an array of numbers, got dtype {array.dtype}.")
    if array.ndim < 2:
        raise UsageError(
            f"{name} has shape {array.shape}; a demonstration is (M, ...) frames, one row per "
            f"frame (M frames of D values: (M, D); one value per frame: {name}[:, None])."
        )
    if len(array) == 0:
        raise UsageError(
            f"{name} has no frames (shape {array.shape}); a demonstration needs at least one."
        )
    finite = np.isfinite(array.reshape(len(array), -1)).all(axis=1)
    if not finite.all():
        bad = np.flatnonzero(~finite)
        raise UsageError(
            f"{name} has NaN or inf in {len(bad)} of its {len(array)} frames (frame(s) "
            f"{_listed(bad)}); fix or drop those frames before making the reward."
        )
    what = getattr(distance, "__name__", type(distance).__name__)
    try:
        cost = np.asarray(distance(array[None, :1], array))
    except (ValueError, TypeError, IndexError) as error:
        raise UsageError(
            f"{what} cannot compare {name}'s frames of shape {array.shape[1:]} ({error}); give "
            "the demo in the space the distance reads (its frame shape)."
        ) from error
    if cost.shape != (1, 1, len(array)):
        raise UsageError(
            f"{what} turned a learner batch (1, 1, {', '.join(map(str, array.shape[1:]))}) and "
            f"{name} {array.shape} into costs of shape {cost.shape}, not (1, 1, {len(array)}): "
            f"its frames are not of the rank it reads."
        )
    if not np.isfinite(cost).all():
        raise UsageError(f"{what} gives non-finite costs between {name}'s own frames.")
    return array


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


def _reward_normaliser_below(venv: VecEnv) -> str | None:
    import gymnasium

    inner: Any = venv
    while isinstance(inner, VecEnvWrapper):
        if isinstance(inner, VecNormalize) and inner.norm_reward:
            return "VecNormalize(norm_reward=True)"
        inner = inner.venv
    if any(venv.env_is_wrapped(gymnasium.wrappers.NormalizeReward)):
        return "gymnasium.wrappers.NormalizeReward"
    return None


def refuse_reward_normaliser(env: Any) -> None:
    """Raise if ``env`` (a VecEnv, or None) normalises rewards it returns: it would see only the
    env's own reward, and the sequence reward added in the buffer would stay raw."""
    if isinstance(env, VecNormalize) and env.norm_reward:
        raise ValueError(_NORMALISER_FIX.format(name="VecNormalize(norm_reward=True)"))


_NORMALISER_FIX = (
    "{name} normalises only the env's own reward; the sequence reward is added later, in the "
    "buffer, so the two would be mixed on different scales. Use VecNormalize(norm_reward=False) "
    "(normalising observations is fine) and scale the sequence reward instead: "
    "SequenceReward(scale=...) or SequenceReward(first_episode_scale=10) (the releases' rule)."
)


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
        normaliser = _reward_normaliser_below(venv)
        if normaliser is not None:
            raise ValueError(_NORMALISER_FIX.format(name=normaliser))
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
