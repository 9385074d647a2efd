"""The off-policy machinery every off-policy env shares: :class:`OffPolicyConfig` (the learner's
fields and their checks, the update ratio), :class:`OffPolicyRun` (the vector env, the model
and the replay capacity) and :func:`play_episodes` (deterministic evaluation episodes).

An env's config subclasses :class:`OffPolicyConfig`, adds its task field and settings, says how
long a rollout is (``rollout_steps``, and :meth:`OffPolicyConfig.rollout_of` for a saved
config) and which rewards it takes (``valid_rewards``); its run subclasses :class:`OffPolicyRun`
with its envs (:meth:`OffPolicyRun.env_fns`) and its evaluation.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from seqreward.errors import UsageError
from seqreward.training.common import (
    DEFAULT_UPDATES_PER_STEP,
    check_reward_name,
    check_updates_per_step,
    field_defaults,
    legacy_updates_per_step,
    planned_updates,
    updates_per_rollout,
)
from seqreward.training.run import Run, RunConfig

if TYPE_CHECKING:
    from seqreward.integration import EpisodeRewardVecEnv


@dataclass
class OffPolicyConfig(RunConfig):
    """The fields an off-policy run shares, with their checks (an env's config subclasses it,
    overriding defaults where its release differs).

    Attributes:
        algo: one of the class's :attr:`ALGOS` (``sac``: Stable-Baselines3; ``crossq``: SBX).
        crossq_critic_width: CrossQ's critic hidden width.
        n_envs: parallel envs; one episode per env per rollout.
        learning_rate, batch_size, gamma, tau, net_arch: the learner's settings.
        learning_starts: agent steps before the first update.
        updates_per_step: gradient updates per agent step (0.125: one per vector step of 8
            envs, every record made before the field existed). Each rollout is followed by
            ``updates_per_step`` x its agent steps updates, rounded to the nearest whole one.
        buffer_size: replay capacity (None: min(1e6, steps), which never drops a transition).
        eval_episodes: deterministic episodes per evaluation.
        late_evals: extra evaluations over the last ``eval_every`` steps.
        first_episode_scale: None (off) or the ORCA / TemporalOT releases' target (10): the
            first training episode's return fixes the factor every sequence reward is
            multiplied by (checkpoints keep it).
        reward_options: further :func:`seqreward.sequence_reward` options.
        device: torch device of SB3's networks (``cpu``, ``cuda``, ``cuda:N``, ``mps``,
            ``auto``); CrossQ runs on JAX's default device.

    The :class:`~seqreward.training.run.RunConfig` fields (``reward``, ``seed``, ``steps``,
    ``eval_every``, ``checkpoint_every``, ``threads``, ``env_reward_weight``) come first.
    """

    ALGOS: ClassVar[tuple[str, ...]] = ("sac", "crossq")
    #: Config fields that must be >= 1 (a subclass adds its own).
    POSITIVE: ClassVar[tuple[str, ...]] = (
        *RunConfig.POSITIVE,
        "n_envs",
        "eval_episodes",
        "batch_size",
        "crossq_critic_width",
    )
    #: Config fields that must be >= 0 (a subclass adds its own).
    NON_NEGATIVE: ClassVar[tuple[str, ...]] = (
        *RunConfig.NON_NEGATIVE,
        "learning_starts",
        "late_evals",
    )
    #: Fields that set the learner and its schedule only: `seqreward diagnose NAME`, which
    #: trains nothing, has no flag for them (a subclass adds its own).
    LEARNER_FIELDS: ClassVar[tuple[str, ...]] = (
        *("algo", "batch_size", "buffer_size", "checkpoint_every", "crossq_critic_width"),
        *("device", "eval_episodes", "eval_every", "gamma", "late_evals", "learning_rate"),
        *("learning_starts", "n_envs", "net_arch", "steps", "tau", "threads", "updates_per_step"),
    )

    algo: str = "sac"
    crossq_critic_width: int = 256
    n_envs: int = 8
    learning_rate: float = 1e-3
    batch_size: int = 256
    gamma: float = 0.99
    tau: float = 0.005
    net_arch: list[int] = field(default_factory=lambda: [256, 256])
    learning_starts: int = 5_000
    updates_per_step: float = DEFAULT_UPDATES_PER_STEP
    buffer_size: int | None = None
    eval_episodes: int = 8
    late_evals: int = 0
    first_episode_scale: float | None = None
    reward_options: dict[str, Any] = field(default_factory=dict)
    device: str = "cpu"

    @classmethod
    def valid_rewards(cls) -> tuple[str, ...]:
        """The names ``reward`` takes (a subclass adds its own)."""
        from seqreward.rewards import METHODS

        return tuple(METHODS)

    def __post_init__(self) -> None:
        """The shared checks; a subclass checks its own fields, then calls this."""
        check_reward_name(self.reward, self.valid_rewards())
        if self.algo not in self.ALGOS:
            raise UsageError(f"algo must be one of {', '.join(self.ALGOS)}, got {self.algo!r}.")
        if not re.fullmatch(r"cpu|auto|mps|cuda(:\d+)?", str(self.device)):
            raise UsageError(f"device must be cpu, cuda, cuda:N, mps or auto, got {self.device!r}.")
        super().__post_init__()  # POSITIVE, NON_NEGATIVE, learning_rate, first_episode_scale
        check_updates_per_step(self.updates_per_step, self.rollout_steps)
        if self.replay_capacity < self.rollout_steps:
            raise UsageError(
                f"the replay buffer ({self.replay_capacity}: buffer_size, or min(1e6, steps)) "
                f"is smaller than one rollout (n_envs x episode length = {self.rollout_steps}); "
                "raise --steps."
            )

    @property
    def replay_capacity(self) -> int:
        """Replay capacity: ``buffer_size``, or min(1e6, steps) (a resumed run grows to it)."""
        return int(self.buffer_size or min(1_000_000, self.steps))

    @classmethod
    def rollout_of(cls, saved: dict[str, Any]) -> int:
        """Agent steps of one rollout of the saved config ``saved`` (every field present)."""
        raise NotImplementedError(f"{cls.__name__} must define rollout_of")

    @classmethod
    def switch_of(cls, saved: dict[str, Any]) -> int | None:
        """The agent step of a saved config's reward switch (None: none)."""
        return None

    @property
    def updates_per_rollout(self) -> int:
        """SB3's ``gradient_steps``: the updates after each rollout."""
        return updates_per_rollout(self.updates_per_step, self.rollout_steps)

    @classmethod
    def upgrade_saved(cls, saved: dict[str, Any]) -> dict[str, Any]:
        """A ``config.json`` config written before ``updates_per_step``: its ``gradient_steps``
        (None: one update per vector step) as the ratio it trained with."""
        if "gradient_steps" not in saved:
            return saved
        merged = {**field_defaults(cls), **saved}
        upgraded = {k: v for k, v in saved.items() if k != "gradient_steps"}
        upgraded["updates_per_step"] = legacy_updates_per_step(
            saved, cls.rollout_of(merged), int(merged["n_envs"])
        )
        return upgraded

    @classmethod
    def updates_made(cls, saved: dict[str, Any], steps: int) -> int:
        """The gradient updates a run of the saved config ``saved`` made in ``steps`` agent
        steps (for records whose summary predates the ``updates`` count)."""
        saved = {**field_defaults(cls), **cls.upgrade_saved(saved)}
        rollout = cls.rollout_of(saved)
        per = updates_per_rollout(saved["updates_per_step"], rollout)
        starts = saved["learning_starts"]
        return planned_updates(steps, rollout, starts, per, cls.switch_of(saved), starts)


class OffPolicyRun(Run):
    """A run of an :class:`OffPolicyConfig`: SAC, CrossQ or DDPG on a
    :class:`~seqreward.integration.EpisodeRewardVecEnv` of :meth:`env_fns`, with the sequence
    replay buffer, ``updates_per_step`` updates per agent step and checkpoints of the replay
    buffer. A subclass defines :meth:`env_fns`, :attr:`frame_key`, ``setup`` and ``evaluate``."""

    #: The ``info`` key of the learner frame the sequence reward compares.
    frame_key: ClassVar[str] = "frame"

    def env_fns(self) -> list[Callable[[], Any]]:
        """One env factory per training env (``config.n_envs`` of them)."""
        raise NotImplementedError(f"{type(self).__name__} must define env_fns")

    @property
    def episode_length(self) -> int:
        """Agent steps of one episode (one rollout is one episode per env)."""
        return self.config.rollout_steps // self.config.n_envs

    def make_venv(self) -> EpisodeRewardVecEnv:
        from stable_baselines3.common.vec_env import DummyVecEnv

        from seqreward.integration import EpisodeRewardVecEnv

        venv = DummyVecEnv(self.env_fns())
        return EpisodeRewardVecEnv(venv, self.reward_fn, frame_key=self.frame_key)

    def algorithm(self) -> type:
        return off_policy_class(self.config.algo)

    def replay_capacity(self) -> int:
        return self.config.replay_capacity

    def new_model(self, venv: Any) -> Any:
        c = self.config
        return off_policy_model(
            c,
            venv,
            buffer_size=c.replay_capacity,
            episode_length=self.episode_length,
            gradient_steps=c.updates_per_rollout,
            tensorboard_log=str(self.out / "tb"),
        )


def play_episodes(
    model: Any,
    envs: Sequence[Any],
    seeds: Sequence[int],
    length: int,
    info_keys: Sequence[str] = (),
    render: bool = False,
) -> dict[str, np.ndarray]:
    """One deterministic episode of ``model``'s policy on each of ``envs`` (reset with
    ``seeds``), played side by side for ``length`` steps; the envs are closed afterwards.

    Returns:
        ``rewards`` (n, T), the env's own reward; each of ``info_keys`` that the envs' infos
        hold, stacked as (n, T, ...); with ``render``, ``images`` (n, T, H, W, 3).
    """
    n = len(envs)
    obs = np.stack([env.reset(seed=int(seed))[0] for env, seed in zip(envs, seeds, strict=True)])
    rewards = np.zeros((n, length))
    infos: dict[str, list] = {}
    images = []
    for t in range(length):
        actions, _ = model.predict(obs, deterministic=True)
        for k, env in enumerate(envs):
            obs[k], rewards[k, t], _, _, info = env.step(actions[k])
            for key in info_keys:
                if key in info:
                    infos.setdefault(key, []).append(np.asarray(info[key]))
        if render:
            images.append(np.stack([env.render() for env in envs]))
    for env in envs:
        env.close()
    result = {"rewards": rewards}
    for key, values in infos.items():  # appended step-major: (T, n, ...) -> (n, T, ...)
        result[key] = np.stack(values).reshape(length, n, *values[0].shape).swapaxes(0, 1)
    if render:
        result["images"] = np.stack(images, axis=1)
    return result


OFF_POLICY_ALGOS = ("sac", "crossq")
# DDPG as DrQ-v2 trains it (twin critics, target noise): SB3's TD3 updating its actor every step
# (seqreward.training.ddpg.DrQDDPG)
DDPG_ALGO = "ddpg"


def off_policy_class(algo: str) -> type:
    """SB3's SAC, SBX's CrossQ (CPU JAX; ``pip install sbx-rl``) or, for ``ddpg``, SB3's TD3 as
    :class:`~seqreward.training.ddpg.DrQDDPG`."""
    if algo == DDPG_ALGO:
        from seqreward.training.ddpg import DrQDDPG

        return DrQDDPG
    if algo == "crossq":
        try:
            from sbx import CrossQ
        except ImportError as error:
            raise UsageError("--algo crossq needs SBX: pip install sbx-rl") from error
        return CrossQ
    if algo != "sac":
        valid = ", ".join((*OFF_POLICY_ALGOS, DDPG_ALGO))
        raise UsageError(f"algo must be one of {valid}, got {algo!r}.")
    from stable_baselines3 import SAC

    return SAC


def off_policy_model(
    config: Any,
    venv: Any,
    *,
    buffer_size: int,
    episode_length: int,
    gradient_steps: int,
    tensorboard_log: str,
) -> Any:
    """A SAC or CrossQ model on an :class:`~seqreward.integration.EpisodeRewardVecEnv`, trained
    ``gradient_steps`` times per rollout (one ``episode_length`` episode per env) with the
    sequence replay buffer.

    ``config`` needs ``algo``, ``learning_rate``, ``learning_starts``, ``batch_size``,
    ``gamma``, ``net_arch``, ``seed``, ``device``, ``crossq_critic_width`` (CrossQ: no target
    network, batch-normalised critic) and ``tau`` (SAC's and DDPG's target update); it may have
    ``n_step_returns`` (default 1). ``ddpg`` also needs ``exploration_noise`` (the Gaussian
    action noise's starting std; :func:`exploration_schedule` moves it), ``target_noise``,
    ``target_noise_clip`` and ``trunk_width`` (None, or DrQ-v2's LayerNorm trunk of that width
    before each network).
    """
    from seqreward.integration import SequenceReplayBuffer

    c = config
    kwargs: dict[str, Any] = {
        "learning_rate": c.learning_rate,
        "buffer_size": buffer_size,
        "learning_starts": c.learning_starts,
        "batch_size": c.batch_size,
        "gamma": c.gamma,
        "train_freq": (episode_length, "step"),
        "gradient_steps": gradient_steps,
        "replay_buffer_class": SequenceReplayBuffer,
        "replay_buffer_kwargs": {
            "episode_rewards": venv.ledger,
            "n_steps": getattr(c, "n_step_returns", 1),
            "gamma": c.gamma,
        },
        "tensorboard_log": tensorboard_log,
        "seed": c.seed,
        "device": c.device,
        "verbose": 0,
    }
    if c.algo == "crossq":
        width = c.crossq_critic_width
        kwargs["policy_kwargs"] = {"net_arch": {"pi": list(c.net_arch), "qf": [width, width]}}
    elif c.algo == DDPG_ALGO:
        import numpy as np
        from stable_baselines3.common.noise import NormalActionNoise

        size = venv.action_space.shape[0]
        kwargs["action_noise"] = NormalActionNoise(
            np.zeros(size), np.full(size, c.exploration_noise)
        )
        kwargs.update(tau=c.tau, policy_delay=1, target_policy_noise=c.target_noise)
        kwargs["target_noise_clip"] = c.target_noise_clip
        policy: dict[str, Any] = {"net_arch": list(c.net_arch), "n_critics": 2}
        if c.trunk_width is not None:
            from seqreward.training.ddpg import LayerNormTrunk

            policy["features_extractor_class"] = LayerNormTrunk
            policy["features_extractor_kwargs"] = {"width": int(c.trunk_width)}
        kwargs["policy_kwargs"] = policy
    else:
        kwargs["tau"] = c.tau
        kwargs["policy_kwargs"] = {"net_arch": list(c.net_arch)}
    return off_policy_class(c.algo)("MlpPolicy", venv, **kwargs)
