"""Meta-World runs (``seqreward train metaworld``): ORCA's benchmark with a state distance.

The run directory is :class:`~seqreward.training.run.Run`'s. Each evaluation plays
``eval_episodes`` deterministic episodes from fixed placements (seeds 10,000 + k, the same at
every evaluation and for every run) and records ORCA's metric and two success rates::

    success         episodes successful at some step (fraction)
    success_steps   steps with info["success"] per episode, mean (ORCA's metric: 0 .. 63 / 88)
    last_success    episodes successful at their last step (fraction)
    sequence_return the sequence reward's episode return, mean (empty for ``--reward env``)
    env_return      Meta-World's own dense reward's episode return, mean

The setting differs from the release's in two ways: the
reward compares hand and object positions (:func:`seqreward.envs.metaworld.env.learner_frame`),
not ResNet50 features of renders, and the learner is CrossQ (or SAC), not DrQ-v2's DDPG.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.training.common import (
    AUTO_REWARD,
    ENV_REWARD,
    check_reward_name,
    exploration_schedule,
    with_reward_defaults,
)
from seqreward.training.off_policy import (
    DDPG_ALGO,
    OFF_POLICY_ALGOS,
    OffPolicyConfig,
    OffPolicyRun,
    play_episodes,
)

METRIC_FIELDS = [
    "step",
    "success",
    "success_steps",
    "last_success",
    "sequence_return",
    "env_return",
]
SUMMARY_SCORES = ("success", "success_steps", "last_success")
ALGOS = (*OFF_POLICY_ALGOS[::-1], DDPG_ALGO)  # crossq first: the default
EVAL_SEED = 10_000


@dataclass
class MetaWorldConfig(OffPolicyConfig):
    """Everything that defines a Meta-World run.

    Attributes:
        task: a Meta-World MT1 task (``button-press``, ...; the 48 of metaworld 3.1.1's fifty
            whose scripted policy succeeds: :data:`~seqreward.envs.metaworld.env.TASKS`; ORCA's ten
            at the release's episode lengths).
        reward: a :data:`seqreward.METHODS` name, or ``env``: Meta-World v3's own dense reward
            for the task (the learner's ceiling; no sequence reward, no scaling: the field
            trains on it as Meta-World defines it, 0 .. 10 per simulator step, and the
            first-episode rule would make the ceiling depend on one random episode's return).
        misalign: the demonstration: ``medium`` (ORCA's hand-picked misaligned frames, its main
            table; outside its ten tasks ORCA's random fast warp, 3 sections, seed 0), ``none``
            (aligned: every other simulator frame), ``fast`` or ``slow`` (ORCA's random
            misalignment, ``sections`` of five warped, ``misalign_seed``).
        demo: a directory written by ``seqreward demo metaworld`` instead (None: made from the
            scripted policy with ``demo_seed`` and the misalignment above).
        demo_seed: the scripted demonstration's placement seed (0: the shipped demonstration).
        sections, misalign_seed: the random misalignment (``fast`` / ``slow``).
        algo: ``crossq`` (SBX), ``sac`` (Stable-Baselines3) or ``ddpg``: DrQ-v2's DDPG, ORCA's
            learner (SB3's TD3 with twin critics and its actor updated every step; ORCA's
            settings: experiments/metaworld-orca-learner.yaml).
        crossq_critic_width: CrossQ's critic hidden width.
        steps: agent steps (ORCA: 1M).
        seed: RNG seed of the learner and of the training placements.
        n_envs: parallel envs; one episode per env per rollout.
        learning_rate, batch_size, gamma, tau, net_arch: the learner's settings.
        learning_starts: steps before the first update.
        updates_per_step: gradient updates per agent step (0.125: one per vector step of the 8
            envs, every record made before the field existed; ORCA's learner: 0.5). Each
            rollout is followed by ``updates_per_step`` x its agent steps updates, rounded to
            the nearest whole update.
        buffer_size: replay capacity (None: min(1e6, steps)).
        eval_every, eval_episodes: evaluation period (agent steps) and deterministic episodes.
        late_evals: extra evaluations over the last ``eval_every`` steps.
        checkpoint_every: agent steps between checkpoints (rounded up to whole rollouts).
        transform, tau_reward: the matching rewards' transform and its exp temperature (the
            cost is in metres: 0.1 gives rewards a useful range; ORCA and TemporalOT keep their
            release's transform, ORCA with this temperature).
        env_reward_weight: the env's own reward (``env``'s) added to the sequence reward at
            this weight (0: pure imitation, every committed record).
        first_episode_scale: the releases' scaling target (10): the first episode's return
            fixes the factor every reward is multiplied by; None: off.
        reward_options: further :func:`seqreward.sequence_reward` options.
        n_step_returns: the critics' targets sum this many rewards (ORCA: 3; any algo).
        exploration_noise, exploration_noise_final: ``ddpg``'s Gaussian action noise std,
            linear from the first to the second over the run (over each phase with
            ``pretrain_reward``: exploration restarts at the switch), set before each rollout.
        target_noise, target_noise_clip: ``ddpg``'s target-policy smoothing noise and its clip.
        trunk_width: ``ddpg`` only: DrQ-v2's Linear-LayerNorm-tanh trunk of this width before
            the actor's and each critic's MLP (ORCA: 50); None: none.
        switch_critic_updates: ``ddpg`` with ``pretrain_reward`` only: the first this many
            updates after the switch train the critics alone (ORCA: 6,000; the actor and the
            target networks wait, as TD3 moves its targets with its actor).
        pretrain_reward: None, or a reward trained with for the first ``pretrain_steps``
            before ``reward`` takes over: ORCA's plotted "ORCA" is ``--reward orca
            --pretrain-reward temporal-ot`` at half the budget each. At the switch the policy
            and critics are kept, the replay buffer is emptied, the new reward's first episode
            fixes its own scale, and ``learning_starts`` steps of random actions restart
            exploration (the release's critic-only updates at the switch are not made).
        pretrain_steps: agent steps with ``pretrain_reward`` (a multiple of ``n_envs`` x the
            episode length).
        threads: torch and numba threads.
        device: torch device of SAC's networks.
    """

    task: str = "button-press"
    misalign: str = "medium"
    demo: str | None = None
    demo_seed: int = 0
    sections: int = 1
    misalign_seed: int = 0
    algo: str = "crossq"
    steps: int = 200_000
    learning_starts: int = 4_000
    eval_every: int = 10_000
    eval_episodes: int = 10
    transform: str = "exp"
    tau_reward: float = 0.1
    first_episode_scale: float | None = 10.0
    n_step_returns: int = 1
    exploration_noise: float = 0.4
    exploration_noise_final: float = 0.0
    target_noise: float = 0.1
    target_noise_clip: float = 0.3
    trunk_width: int | None = None
    switch_critic_updates: int = 0
    pretrain_reward: str | None = None
    pretrain_steps: int = 0

    ALGOS = ALGOS
    POSITIVE = (*OffPolicyConfig.POSITIVE, "n_step_returns")
    LEARNER_FIELDS = (
        *OffPolicyConfig.LEARNER_FIELDS,
        *("exploration_noise", "exploration_noise_final", "n_step_returns", "pretrain_reward"),
        *("pretrain_steps", "switch_critic_updates", "target_noise", "target_noise_clip"),
        "trunk_width",
    )
    NON_NEGATIVE = (
        *OffPolicyConfig.NON_NEGATIVE,
        "exploration_noise",
        "exploration_noise_final",
        "target_noise",
        "target_noise_clip",
        "switch_critic_updates",
    )

    @classmethod
    def valid_rewards(cls) -> tuple[str, ...]:
        """The names ``reward`` takes."""
        from seqreward.rewards import METHODS

        return (*METHODS, ENV_REWARD, AUTO_REWARD)

    def __post_init__(self) -> None:
        from seqreward.envs.metaworld.env import check_task
        from seqreward.rewards import METHODS

        self.task = check_task(self.task)
        super().__post_init__()
        if self.misalign not in ("none", "medium", "fast", "slow"):
            raise UsageError(f"misalign must be none, medium, fast or slow, got {self.misalign!r}.")
        if not self.tau_reward > 0:
            raise UsageError(f"tau_reward must be > 0, got {self.tau_reward}.")
        if self.trunk_width is not None and (self.algo != DDPG_ALGO or self.trunk_width < 1):
            raise UsageError(
                f"trunk_width is DDPG's LayerNorm trunk: set it (>= 1) with algo ddpg only, or "
                f"leave it None; got trunk_width={self.trunk_width} with algo {self.algo}."
            )
        if self.switch_critic_updates and (self.algo != DDPG_ALGO or self.pretrain_reward is None):
            raise UsageError(
                "switch_critic_updates are DDPG's critic-only updates after a reward switch: "
                f"set them with algo ddpg and pretrain_reward, or leave them 0; got algo "
                f"{self.algo} and pretrain_reward {self.pretrain_reward}."
            )
        if self.pretrain_reward is not None:
            self._check_pretraining(METHODS)
        if self.demo is not None:
            from seqreward.envs.metaworld.demos import load_demo

            load_demo(self.demo)  # a missing demo directory fails before training starts

    def _check_pretraining(self, methods) -> None:
        check_reward_name(self.pretrain_reward, methods, "pretrain_reward")
        if self.reward == ENV_REWARD:
            raise UsageError("pretrain_reward switches sequence rewards; --reward env has none.")
        if self.pretrain_reward == self.reward:
            raise UsageError(f"pretrain_reward is the run's reward ({self.reward}); drop it.")
        rollout = self.rollout_steps
        if not 0 < self.pretrain_steps < self.steps or self.pretrain_steps % rollout:
            nearest = max(rollout, round(self.pretrain_steps / rollout) * rollout)
            raise UsageError(
                f"pretrain_steps must be a multiple of one rollout ({rollout} = n_envs x "
                f"episode length) between 0 and steps ({self.steps}), got "
                f"{self.pretrain_steps}; e.g. {nearest}."
            )

    @property
    def episode_length(self) -> int:
        from seqreward.envs.metaworld.env import agent_steps

        return agent_steps(self.task)

    @property
    def rollout_steps(self) -> int:
        return self.n_envs * self.episode_length

    @classmethod
    def rollout_of(cls, saved: dict[str, Any]) -> int:
        from seqreward.envs.metaworld.env import agent_steps

        return int(saved["n_envs"]) * agent_steps(saved["task"])

    @classmethod
    def switch_of(cls, saved: dict[str, Any]) -> int | None:
        return saved["pretrain_steps"] if saved["pretrain_reward"] else None


def demonstration(config: MetaWorldConfig) -> np.ndarray:
    """The run's (M, 9) demonstration frames."""
    from seqreward.envs.metaworld.demos import aligned_demo, demo_indices, load_demo
    from seqreward.envs.metaworld.env import learner_frame

    if config.demo is not None:
        return load_demo(config.demo)
    states, success = aligned_demo(config.task, config.demo_seed)
    indices = demo_indices(
        config.task, len(states), config.misalign, config.sections, config.misalign_seed, success
    )
    return learner_frame(states[indices])


#: Each reward's CLI default temperature, from the Meta-World tuning sweep on button-press (a
#: test checks this table against its records and diagnosis): ``seqreward train metaworld
#: --reward R`` takes them where no flag sets them. ORCA: the best tau; SDTW+: the gamma named for
#: it among tied ones. TemporalOT's three eps tied at 0 and only 0.01 (the comparison's) is also
#: flagged order-blind on the demo, so the default is the smoother of the two others, 0.03.
#: OT, DTW and nearest tied at the config's tau 0.1.
TUNED_REWARD_DEFAULTS: dict[str, dict[str, Any]] = {
    "orca": {"tau_reward": 0.3},
    "sdtw+": {"reward_options": {"gamma": 0.1}},
    "temporal-ot": {"reward_options": {"eps": 0.03}},
}


def reward_options(config: MetaWorldConfig, reward: str) -> dict[str, Any]:
    """The :func:`seqreward.sequence_reward` options of ``reward`` in a run of ``config``:
    the config's ``reward_options`` (for its own reward), its transform (methods without a
    release to follow) and its temperature (those and ORCA's similarity)."""
    from seqreward.rewards import METHODS

    options = dict(config.reward_options) if reward == config.reward else {}
    if not METHODS[reward].release:
        options.setdefault("transform", config.transform)
    if reward == "orca" or not METHODS[reward].release:
        options.setdefault("tau", config.tau_reward)
    return options


def sequence_reward_fn(config: MetaWorldConfig, demo: np.ndarray, reward: str | None = None):
    """The run's :class:`~seqreward.integration.SequenceReward` over (B, T, 9) positions, for
    ``reward`` (default: the run's; its pretraining reward is the other one used)."""
    from seqreward.distance import euclidean_distance
    from seqreward.integration import SequenceReward

    reward = reward or config.reward
    return SequenceReward(
        demo,
        euclidean_distance,
        reward,
        first_episode_scale=config.first_episode_scale,
        **reward_options(config, reward),
    )


def diagnosis_setup(
    config: MetaWorldConfig,
    seeds: Sequence[int] = (1, 2, 3, 4, 5),
    policy_runs: Sequence[str | Path] = (),
    progress: bool = False,
):
    """What ``seqreward diagnose metaworld`` scores (:class:`~seqreward.diagnosis.EnvDiagnosis`).

    References, one episode per placement seed: the scripted expert (true); the expert holding
    still after 10 and 20 agent steps and a hand that never moves (failing, they stop); random
    actions (failing); trained runs' final policies: failing (ranked) when none of their
    episodes succeeds, so a reward that pays the failure a learner found more than the expert
    does not rank the expert first, else neutral (shown, not ranked: they do the task, at their
    own pace); and the expert's own episodes reversed, a probe for the order-blind flag.
    Rewards: the state distance and options of a run of ``config``; each reward's own row at
    the values ``train metaworld --reward R`` trains with (:func:`trained_config`).
    """
    from seqreward.diagnosis import EnvDiagnosis, Reference, RewardVariant
    from seqreward.distance import euclidean_distance
    from seqreward.envs.metaworld.demos import EXPERT, policy_name, reference_episodes
    from seqreward.rewards import METHODS

    learned = learned_policies(policy_runs, config.task)
    found = reference_episodes(config.task, seeds, (0, 10, 20), learned, progress)
    refs = []
    for name, (frames, success_steps) in found.items():
        if name == EXPERT:
            refs.append(Reference(name, frames, "true"))
        elif name in learned:
            refs.append(Reference(name, frames, "fails" if not success_steps.any() else "neutral"))
        elif name == policy_name(random_actions=True):
            refs.append(Reference(name, frames, "fails"))
        else:
            refs.append(Reference(name, frames, "fails", "stops"))
    # the expert's own episodes reversed, a probe for order-blindness; no stalled probe: the
    # expert succeeds early and holds, so stalling three quarters of the way is the task done
    expert = found[EXPERT][0]
    refs.append(Reference("expert, reversed", expert[:, ::-1], "probe", "reversed"))
    options = {m: reward_options(config, m) for m in METHODS}
    trained = {m: reward_options(trained_config(config, m), m) for m in METHODS}
    return EnvDiagnosis(
        demo=demonstration(config),
        distance=euclidean_distance,
        references=refs,
        options=options,
        variants=[RewardVariant(m, trained[m]) for m in METHODS],
    )


def trained_config(config: MetaWorldConfig, reward: str) -> MetaWorldConfig:
    """``config`` as ``seqreward train metaworld --reward REWARD`` would run it
    (:func:`~seqreward.training.common.with_reward_defaults` of :data:`TUNED_REWARD_DEFAULTS`)."""
    return with_reward_defaults(config, reward, TUNED_REWARD_DEFAULTS)


def learned_policies(
    run_dirs: Sequence[str | Path], task: str
) -> dict[str, Callable[[np.ndarray], np.ndarray]]:
    """Label -> the deterministic final policy of each finished Meta-World run of ``task``
    (its ``model.zip``), as (40,) observation -> (4,) action. Labels: ``learned: <reward>
    seed <s>`` (with the run's reward options when it has any)."""
    from seqreward.training.off_policy import off_policy_class
    from seqreward.training.resume import resume_config

    policies = {}
    for run_dir in map(Path, run_dirs):
        config = resume_config(MetaWorldRun, run_dir)  # no config.json: a UsageError
        if config.task != task:
            raise UsageError(
                f"--policy-runs: {run_dir} is a {config.task} run; the audit is of {task}."
            )
        if not (run_dir / "model.zip").is_file():
            raise UsageError(
                f"--policy-runs: {run_dir} has no model.zip (unfinished, or its files did not "
                "travel with its records); resume it or train it again."
            )
        model = off_policy_class(config.algo).load(run_dir / "model.zip", device=config.device)
        shown = ", ".join(f"{k}={v}" for k, v in sorted(config.reward_options.items()))
        label = f"learned: {config.reward}" + (f" ({shown})" if shown else "")
        label += f" seed {config.seed}"
        if label in policies:
            raise UsageError(f"--policy-runs names two runs labelled {label!r}.")

        def act(obs: np.ndarray, model=model) -> np.ndarray:
            return model.predict(obs[None], deterministic=True)[0][0]

        policies[label] = act
    return policies


class MetaWorldRun(OffPolicyRun):
    """One Meta-World run, resumable (:class:`~seqreward.training.run.Run`)."""

    metric_fields = METRIC_FIELDS
    summary_scores = SUMMARY_SCORES

    def setup(self) -> None:
        self.demo = demonstration(self.config)
        first = self.config.pretrain_reward  # None: the run's reward from the start
        if self.config.reward == ENV_REWARD:
            self.reward_fn = None  # the env's reward alone
        else:
            self.reward_fn = sequence_reward_fn(self.config, self.demo, first)

    def switch_step(self) -> int | None:
        c = self.config
        return c.pretrain_steps if c.pretrain_reward is not None else None

    def final_reward_fn(self):
        return sequence_reward_fn(self.config, self.demo)

    def restart_steps(self) -> int:
        return self.config.learning_starts

    def _switch_reward(self, model, venv) -> None:
        super()._switch_reward(model, venv)
        if self.config.switch_critic_updates:
            model.critic_only_updates = int(self.config.switch_critic_updates)

    def env_fns(self):
        from seqreward.envs.metaworld.env import MetaWorldSequenceEnv

        c = self.config

        def make(seed: int):
            return lambda: MetaWorldSequenceEnv(c.task, seed=seed)

        return [make(c.seed * 1000 + k) for k in range(c.n_envs)]

    def callbacks(self) -> list:
        c = self.config
        if c.algo != DDPG_ALGO:
            return []
        if c.pretrain_reward is None:
            phases = [(0, c.steps)]
        else:  # exploration restarts with the final reward
            phases = [(0, c.pretrain_steps), (c.pretrain_steps, c.steps - c.pretrain_steps)]
        return [exploration_schedule(c.exploration_noise, c.exploration_noise_final, phases)]

    def evaluate(self, model, step: int) -> dict[str, Any]:
        """``eval_episodes`` deterministic episodes from fixed placements."""
        episodes = self.episodes(model, self.config.eval_episodes)
        success = episodes["success"]  # (n, T) bool
        frames = episodes["frames"]
        sequence_return = (
            "" if self.reward_fn is None else float(self.reward_fn(frames).sum(axis=1).mean())
        )
        return {
            "step": step,
            "success": float(success.any(axis=1).mean()),
            "success_steps": float(success.sum(axis=1).mean()),
            "last_success": float(success[:, -1].mean()),
            "sequence_return": sequence_return,
            "env_return": float(episodes["env_rewards"].sum(axis=1).mean()),
        }

    def episodes(self, model, n: int, render: bool = False) -> dict[str, np.ndarray]:
        """``n`` deterministic episodes, placements seeded :data:`EVAL_SEED` + k.

        Returns:
            ``frames`` (n, T, 9), ``success`` (n, T) bool, ``env_rewards`` (n, T) (Meta-World's
            own reward), ``images`` (n, T, H, W, 3) with ``render``.
        """
        from seqreward.envs.metaworld.env import MetaWorldSequenceEnv

        c = self.config
        mode = "rgb_array" if render else None
        seeds = [EVAL_SEED + k for k in range(n)]
        envs = [MetaWorldSequenceEnv(c.task, seed=seed, render_mode=mode) for seed in seeds]
        episodes = play_episodes(
            model, envs, seeds, c.episode_length, ("frame", "success"), render=render
        )
        result = {
            "frames": episodes["frame"].astype(float),
            "success": episodes["success"].astype(bool),
            "env_rewards": episodes["rewards"],
        }
        if render:
            result["images"] = episodes["images"]
        return result

    def summary_extra(self, model) -> dict[str, Any]:
        return {"demo_frames": len(self.demo), "episode_length": self.config.episode_length}

    def write_media(self, model) -> None:
        """``policy.gif``: one deterministic evaluation episode, rendered."""
        import imageio.v3 as iio

        from seqreward.io import atomic_write

        images = list(self.episodes(model, 1, render=True)["images"][0])
        atomic_write(
            self.out / "policy.gif", lambda tmp: iio.imwrite(tmp, images, duration=50, loop=0)
        )
