"""Train SAC on humanoid sequence following: ``seqreward train humanoid``.

The run directory has the navigation layout (``config.json``, ``metrics.csv``, ``tb/``,
``model.zip``, ``summary.json``) plus ``policy.gif`` (the final policy beside the
demonstration) and ``checkpoint/`` (model, replay buffer, RNG states), written atomically every
``checkpoint_every`` steps at a rollout boundary. ``--resume RUN_DIR`` continues from the last
checkpoint with no lost or repeated environment steps: every rollout is one whole 120-step
episode per env, so a checkpoint never splits an episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.envs.humanoid.demos import load_demo_frames, load_demo_geoms
from seqreward.errors import UsageError
from seqreward.io import atomic_write
from seqreward.training.common import AUTO_REWARD, configure_threads
from seqreward.training.off_policy import OffPolicyConfig, OffPolicyRun, play_episodes
from seqreward.training.resume import resume_config
from seqreward.training.schedule import evaluation_schedule

ALGOS = ("sac", "crossq")
VIDEO_REWARDS = ("roboclip",)  # whole-video rewards, not a matching of frames
# The standing control: the env's stability reward alone, through the same training code.
CONTROL_REWARDS = ("none",)
STATE_ONLY = (  # why the diagnosis and --reward auto refuse --distance visual
    "the diagnosis scores the state distance, whose temperatures (in metres) do not carry over "
    "to --distance visual: drop it, or name the reward the diagnosis recommends and tune its "
    "temperature on the encoder's costs."
)

# The scores a run's summary gives final_, best_ and last3_ values of.
SUMMARY_SCORES = ("success", "standing_success", "varied_success", "varied_standing_success")

METRIC_FIELDS = [
    "step",
    "success",
    "success_std",
    "standing_success",
    "standing_fraction",
    "ends_standing",
    "varied_success",
    "varied_success_std",
    "varied_standing_success",
    "varied_ends_standing",
    "torso_height",
    "return",
    "sequence_return",
]


@dataclass
class HumanoidConfig(OffPolicyConfig):
    """Everything that defines a humanoid run (the release's SAC settings by default:
    sources.md in the documentation, "Humanoid: the learner").

    Attributes:
        task: task id (``left-arm-out``, ...) or a directory written by ``seqreward demo``.
        reward: a :data:`seqreward.METHODS` name, ``roboclip`` (visual distance), or ``none``:
            the standing control, the env's stability reward alone (every sequence reward is 0;
            the metrics still score the policy against ``task``'s demonstration).
        algo: ``sac`` (Stable-Baselines3) or ``crossq`` (SBX, CPU JAX; ``pip install sbx-rl``).
        crossq_critic_width: hidden width of CrossQ's critic (the SBX default is 2048).
        steps: total environment steps (2M in the paper).
        seed: RNG seed (9).
        n_envs: parallel envs (8); one episode per env per rollout.
        episode_length: steps per episode (120).
        learning_rate, batch_size, tau, gamma, net_arch: SAC settings.
        learning_starts: steps collected before the first update (5,000).
        updates_per_step: gradient updates per agent step (0.125: 120 per rollout of 8 x 120
            steps, every record made before the field existed; the paper's SAC: 1).
        buffer_size: replay capacity; None = min(1e6, steps), which changes nothing (the buffer
            never holds more than ``steps`` transitions) and keeps checkpoints small; a run
            resumed with a larger ``steps`` grows its reloaded buffer to the same rule.
        eval_every, eval_episodes: evaluation period in env steps and episodes (20k, 8): the
            paper's deterministic episodes. Their initial states differ only by the env's 1e-2
            reset noise, so a deterministic policy plays (nearly) the same episode 8 times:
            they measure one trajectory from the nominal start, not a spread.
        eval_varied_episodes: further deterministic episodes per evaluation from initial states
            with ``eval_varied_noise`` reset noise (fixed seeds: the same states at every
            evaluation and for every run, so methods are compared on paired starts); 0 = none.
        eval_varied_noise: their uniform qpos/qvel reset noise (0.1, ten times the env's).
        late_evals: extra evaluations spread evenly over the last ``eval_every`` steps (4 with
            100k steps and ``eval_every`` 20k: 84k, 88k, 92k, 96k), so that the mean of the last
            three evaluations averages nearby policies; 0 = the paper's schedule.
        checkpoint_every: env steps between checkpoints (rounded up to whole rollouts).
        transform, bonus_normalize: the release's humanoid reward (exp; "+" reward / M).
            ORCA and TemporalOT keep their own release's reward (``reward_options`` can set
            their ``transform``).
        geoms: ``arms`` (default) or ``all`` geoms in the distance.
        distance: ``state`` (privileged geom positions) or ``visual`` (rendered frames through
            the visual encoder; the learner never sees the state).
        encoder: visual encoder: a model directory (``seqreward encoder train``) or a shipped
            one by name, ``front+top`` (the default, None) or ``front`` (the paper's one view).
        uncertainty: visual only: ``distance`` scales the distance by both frames'
            uncertainties before matching (eq. 5), ``reward`` multiplies each step's reward by
            its confidence after matching (the release's default), ``none`` neither.
        reward_scale: multiplies the sequence reward before it is added to the stability reward.
        first_episode_scale: None (default: off) or the ORCA / TemporalOT releases' target
            (10): the first training episode's return fixes the factor every sequence reward is
            multiplied by (:class:`~seqreward.integration.SequenceReward`); checkpoints keep the
            factor, so a resumed run goes on with the same one.
        reward_options: further :func:`seqreward.sequence_reward` options.
        env_reward_weight: the weight of the env's stability reward, added to the sequence
            reward (1: the paper's reward, every committed record; 0: pure imitation).
        threads: torch and numba threads.
        device: torch device of SAC's networks (``cpu``, ``cuda``, ``auto``); CrossQ runs on JAX's
            default device.
    """

    task: str = "left-arm-out"
    steps: int = 2_000_000
    seed: int = 9
    episode_length: int = 120
    eval_every: int = 20_000
    eval_varied_episodes: int = 8
    eval_varied_noise: float = 0.1
    checkpoint_every: int = 20_000
    transform: str = "exp"
    bonus_normalize: bool = True
    geoms: str = "arms"
    distance: str = "state"
    encoder: str | None = None
    uncertainty: str = "distance"
    reward_scale: float = 1.0
    env_reward_weight: float = 1.0

    ALGOS = ALGOS
    POSITIVE = (*OffPolicyConfig.POSITIVE, "episode_length")
    NON_NEGATIVE = (*OffPolicyConfig.NON_NEGATIVE, "eval_varied_episodes", "eval_varied_noise")

    @classmethod
    def valid_rewards(cls) -> tuple[str, ...]:
        """The names ``reward`` takes."""
        from seqreward.rewards import METHODS

        return (*METHODS, *VIDEO_REWARDS, *CONTROL_REWARDS, AUTO_REWARD)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.distance not in ("state", "visual"):
            raise UsageError(f"distance must be 'state' or 'visual', got {self.distance!r}.")
        if self.reward == AUTO_REWARD and self.distance == "visual":
            raise UsageError(f"--reward auto: {STATE_ONLY}")
        if self.reward in VIDEO_REWARDS and self.distance != "visual":
            raise UsageError(f"--reward {self.reward} compares videos: add --distance visual.")
        if self.distance == "visual":
            from seqreward.visual.encoder import encoder_dir

            encoder_dir(self.encoder)  # a missing model directory fails before training starts
        if self.uncertainty not in ("distance", "reward", "none"):
            raise UsageError(
                f"uncertainty must be 'distance', 'reward' or 'none', got {self.uncertainty!r}."
            )
        if self.geoms not in ("arms", "all"):
            raise UsageError(f"geoms must be 'arms' or 'all', got {self.geoms!r}.")
        if self.first_episode_scale is not None and self.reward in (
            *VIDEO_REWARDS,
            *CONTROL_REWARDS,
        ):
            raise UsageError(f"first_episode_scale is for matching rewards, not {self.reward}.")
        try:  # a shipped task or a demo directory
            load_demo_geoms(self.task)
        except ValueError as error:
            raise UsageError(f"task: {error}") from error

    def eval_steps(self) -> list[int]:
        """The env steps after which the run evaluates (each at the next rollout boundary):
        every ``eval_every``, ``late_evals`` more over the last ``eval_every``, and the end."""
        return evaluation_schedule(self.steps, self.eval_every, self.late_evals)

    @property
    def rollout_steps(self) -> int:
        return self.n_envs * self.episode_length

    @classmethod
    def rollout_of(cls, saved: dict[str, Any]) -> int:
        return int(saved["n_envs"]) * int(saved["episode_length"])


def _demo(config: HumanoidConfig) -> np.ndarray:
    return load_demo_geoms(config.task)


def sequence_reward_fn(config: HumanoidConfig, encoder=None):
    """The run's episode reward: frames (B, T, ...) -> rewards (B, T).

    State distance: frames are (18, 3) geom positions. Visual distance: frames are rendered
    uint8 images, encoded in one batch per call; the demonstration is encoded once here.
    """
    from functools import partial

    from seqreward.distance import ALL_GEOMS, ARM_GEOMS, pose_distance
    from seqreward.integration import SequenceReward
    from seqreward.rewards import METHODS

    geoms = ARM_GEOMS if config.geoms == "arms" else ALL_GEOMS
    if config.reward in CONTROL_REWARDS:
        return no_sequence_reward
    if config.distance == "state":
        options = reward_options(config)
        distance = partial(pose_distance, geoms=geoms)
        return SequenceReward(
            _demo(config),
            distance,
            config.reward,
            config.reward_scale,
            first_episode_scale=config.first_episode_scale,
            **options,
        )

    from seqreward.distance import encoding_confidence, visual_distance

    encoder = encoder or load_encoder(config)
    demo_frames = load_demo_frames(config.task, encoder.spec.render_spec())
    if config.reward in VIDEO_REWARDS:
        from seqreward.rewards.video import VideoSimilarityReward, time_pooled_features

        return VideoSimilarityReward(
            demo_frames, time_pooled_features(encoder), config.reward_scale
        )
    assert config.reward in METHODS
    return SequenceReward(
        encoder.encode(demo_frames),
        partial(visual_distance, geoms=geoms, scale=config.uncertainty == "distance"),
        config.reward,
        config.reward_scale,
        featurize=encoder.encode,
        step_weight=encoding_confidence if config.uncertainty == "reward" else None,
        first_episode_scale=config.first_episode_scale,
        **reward_options(config),
    )


def no_sequence_reward(frames: np.ndarray) -> np.ndarray:
    """The standing control's sequence reward: frames (B, T, ...) -> zeros (B, T)."""
    return np.zeros(np.shape(frames)[:2])


def reward_options(config: HumanoidConfig) -> dict[str, Any]:
    """The :func:`seqreward.sequence_reward` options of a run (transform, "+" normalisation)."""
    from seqreward.rewards import METHODS

    options = dict(config.reward_options)
    if not METHODS[config.reward].release:  # ORCA and TemporalOT keep their release's reward
        options = {"transform": config.transform, **options}
    if METHODS[config.reward].progress_bonus:
        options.setdefault("bonus_normalize", config.bonus_normalize)
    return options


def load_encoder(config: HumanoidConfig):
    from seqreward.visual.encoder import VisualEncoder

    return VisualEncoder.load(config.encoder, threads=config.threads)


def _make_env(config: HumanoidConfig, render: Any = None, **options: Any):
    """An env factory; with the visual distance each step's frame is rendered into the info,
    as ``render`` (the encoder's ``RenderSpec``) says.
    ``options``: further :class:`HumanoidSequenceEnv` arguments (``reset_noise_scale``)."""
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv
    from seqreward.visual.rendering import RenderSpec

    frames = config.distance == "visual"

    def make():
        return HumanoidSequenceEnv(
            config.episode_length,
            render_mode="rgb_array" if frames else None,
            frame_in_info=frames,
            **(render or RenderSpec()).env_kwargs(),
            **options,
        )

    return make


class HumanoidRun(OffPolicyRun):
    """One humanoid run, resumable (:class:`~seqreward.training.run.Run`)."""

    metric_fields = METRIC_FIELDS
    summary_scores = SUMMARY_SCORES

    def __init__(
        self, config: HumanoidConfig, out: str | Path, progress: bool = True, spec: Any = None
    ) -> None:
        super().__init__(config, out, progress, spec)
        self.render_spec = None  # the encoder's RenderSpec (visual distance)

    def setup(self) -> None:
        c = self.config
        self.demo = _demo(c)
        encoder = load_encoder(c) if c.distance == "visual" else None
        self.render_spec = encoder.spec.render_spec() if encoder else None
        self.reward_fn = sequence_reward_fn(c, encoder)

    @property
    def frame_key(self) -> str:
        return "frame" if self.config.distance == "visual" else "geom_xpos"

    def env_fns(self):
        return [_make_env(self.config, render=self.render_spec)] * self.config.n_envs

    def evaluate(self, model, step: int) -> dict[str, Any]:
        """The paper's deterministic episodes, then those from varied initial states: ordered
        success, the standing-aware numbers (:func:`score_episode`), torso height, returns."""
        c = self.config
        scores, heights, returns, sequence = self._episodes(model, c.eval_episodes, 10_000)
        success = np.array([s.success for s in scores])
        row = {
            "step": step,
            "success": float(success.mean()),
            "success_std": float(success.std()),
            "standing_success": float(np.mean([s.standing_success for s in scores])),
            "standing_fraction": float(np.mean([s.standing_fraction for s in scores])),
            "ends_standing": float(np.mean([s.ends_standing for s in scores])),
            "varied_success": "",
            "varied_success_std": "",
            "varied_standing_success": "",
            "varied_ends_standing": "",
            "torso_height": float(heights[:, -1].mean()),
            "return": float(returns.mean()),
            "sequence_return": float(sequence.mean()),
        }
        if c.eval_varied_episodes:
            varied, *_ = self._episodes(
                model, c.eval_varied_episodes, 20_000, reset_noise_scale=c.eval_varied_noise
            )
            varied_success = np.array([s.success for s in varied])
            row["varied_success"] = float(varied_success.mean())
            row["varied_success_std"] = float(varied_success.std())
            row["varied_standing_success"] = float(np.mean([s.standing_success for s in varied]))
            row["varied_ends_standing"] = float(np.mean([s.ends_standing for s in varied]))
        return row

    def _episodes(self, model, n: int, first_seed: int, **env_options: Any):
        """``n`` deterministic episodes on fresh envs seeded ``first_seed + k``.

        Returns:
            ``(scores, heights (n, T), returns (n,), sequence returns (n,))``; ``scores`` holds
            one :class:`EpisodeScore` per episode.
        """
        from seqreward.envs.humanoid.scores import score_episode

        c = self.config
        envs = [_make_env(c, render=self.render_spec, **env_options)() for _ in range(n)]
        seeds = [first_seed + k for k in range(n)]
        keys = ("geom_xpos", "torso_height", "frame")
        episodes = play_episodes(model, envs, seeds, c.episode_length, keys)
        geoms, heights = episodes["geom_xpos"], episodes["torso_height"]
        # what the reward sees: geoms, or rendered frames for a visual distance
        sequence = self.reward_fn(episodes.get("frame", geoms)).sum(axis=1)
        stability = episodes["rewards"].sum(axis=1)
        scores = [score_episode(geoms[k], self.demo, heights[k]) for k in range(n)]
        return scores, heights, stability + sequence, sequence

    def summary_extra(self, model) -> dict[str, Any]:
        last = self.rows[-1]
        extra = {
            name: float(last[name])
            for name in ("standing_fraction", "ends_standing")
            if last.get(name, "") != ""
        }
        return {
            **{f"final_{k}": v for k, v in extra.items()},
            "final_torso_height": last["torso_height"],
            "still_standing_floor": still_standing_floor(self.demo, self.config.episode_length),
        }

    def write_media(self, model) -> None:
        self.write_video(model)

    def write_video(self, model, size: int = 128) -> None:
        """One deterministic episode: ``policy.gif`` (every other step, the demonstration frame
        beside it), ``rollout.gif`` (every step, learner only, the release's full view, for
        people), ``rollout_geom_xpos.npy`` (T, 18, 3) and, with the visual distance,
        ``rollout_frames.npz`` (``frames``: the episode rendered as the encoder reads frames):
        what ``seqreward inspect --rollout`` reads."""
        import imageio.v3 as iio

        from seqreward.envs.humanoid.env import HumanoidSequenceEnv, shared_renderer
        from seqreward.visual.rendering import RenderSpec

        c = self.config
        render = RenderSpec(size, view=1.0, cameras=("front",))  # for people: the release's view
        demo_frames = load_demo_frames(c.task, render)
        env = HumanoidSequenceEnv(c.episode_length, render_mode="rgb_array", **render.env_kwargs())
        encoder_view = None
        if self.render_spec is not None:
            s = self.render_spec
            encoder_view = shared_renderer(env.model, s.size, s.size, s.view, s.scene, s.cameras)
        obs, _ = env.reset(seed=10_000)
        frames, geoms, encoder_frames = [], [], []
        for _ in range(c.episode_length):
            action, _ = model.predict(obs, deterministic=True)
            obs, _, _, _, info = env.step(action)
            frames.append(env.render())
            geoms.append(info["geom_xpos"])
            if encoder_view is not None:
                encoder_frames.append(encoder_view.render(env.data))
        env.close()
        if encoder_frames:
            atomic_write(
                self.out / "rollout_frames.npz",
                lambda tmp: np.savez_compressed(tmp, frames=np.stack(encoder_frames)),
            )
        side_by_side = [
            np.concatenate([frames[t], demo_frames[t * len(demo_frames) // len(frames)]], axis=1)
            for t in range(1, len(frames), 2)
        ]
        atomic_write(
            self.out / "policy.gif",
            lambda tmp: iio.imwrite(tmp, side_by_side, duration=80, loop=0),
        )
        atomic_write(
            self.out / "rollout.gif", lambda tmp: iio.imwrite(tmp, frames, duration=40, loop=0)
        )
        atomic_write(self.out / "rollout_geom_xpos.npy", lambda tmp: np.save(tmp, np.stack(geoms)))


def inspect_demo(task: str, video: bool, render: Any = None) -> np.ndarray:
    """``seqreward inspect --demo TASK``: a shipped task's (10, 18, 3) geom positions, or its
    frames (``video``) rendered as ``render`` (a ``RenderSpec``; default the shipped encoder's).
    Raises ValueError for a task with no shipped demo."""
    from seqreward.envs.humanoid.demos import load_demo_frames, load_demo_geoms

    geoms = load_demo_geoms(task)
    if not video:
        return geoms.astype(np.float64)
    if render is None:
        from seqreward.visual.encoder import load_spec

        render = load_spec().render_spec()
    return load_demo_frames(task, render)


def still_standing_floor(demo: np.ndarray, episode_length: int = 120) -> float:
    """Ordered success of a humanoid that holds its initial pose, upright, for a whole episode:
    the score no policy needs to learn anything for (the first demo frames are near that pose)."""
    from seqreward.envs.humanoid.env import SPAWN_HEIGHT, HumanoidSequenceEnv
    from seqreward.evaluation import ordered_success

    env = HumanoidSequenceEnv(episode_length)
    env.reset(seed=0)
    env.set_pose(env.init_qpos)
    still = np.repeat(env.geom_positions()[None], episode_length, axis=0)
    env.close()
    return ordered_success(still, demo, np.full(episode_length, SPAWN_HEIGHT))


def replay_final_policy(run_dir: str | Path) -> Path:
    """Rewrite a finished run's videos from its ``model.zip`` (one deterministic episode, as
    training ends: :meth:`HumanoidRun.write_video`), e.g. ``rollout_frames.npz`` for a run
    made before it was written. Returns the run directory."""
    run_dir = Path(run_dir)
    config = resume_config(
        HumanoidRun, run_dir
    )  # a missing or bad config.json is a UsageError here
    if not (run_dir / "model.zip").is_file():
        raise UsageError(f"{run_dir} has no model.zip: the run has not finished; resume it first.")
    run = HumanoidRun(config, run_dir, progress=False)
    configure_threads(config.threads)
    if config.distance == "visual":
        run.render_spec = load_encoder(config).spec.render_spec()
    model = run.algorithm().load(run_dir / "model.zip", device=config.device)
    run.write_video(model)
    return run_dir


def diagnosis_setup(config: HumanoidConfig, seeds=(), policy_runs=(), progress: bool = False):
    """What ``seqreward diagnose humanoid`` scores (:class:`~seqreward.diagnosis.EnvDiagnosis`):
    the demo-only references (:func:`~seqreward.diagnosis.demo_references`: the demo's geom
    poses replayed at the learner's ``episode_length``, stopped, reversed, stalled, ...) under
    the run's state distance and reward options. ``seeds`` draws the misaligned references
    (its first entry); trained policies are not scored here, nor a visual config (STATE_ONLY)."""
    import dataclasses

    from seqreward.diagnosis import EnvDiagnosis, demo_references
    from seqreward.diagnosis.core import config_rewards
    from seqreward.rewards import METHODS

    if config.distance != "state" or policy_runs:
        why = STATE_ONLY if not policy_runs else "it scores no trained policies (--policy-runs)."
        raise UsageError(f"seqreward diagnose humanoid: {why}")
    state = config if config.reward in METHODS else dataclasses.replace(config, reward="sdtw+")
    reward = sequence_reward_fn(state)
    options, variants = config_rewards(state, sequence_reward_fn)
    return EnvDiagnosis(
        demo=reward.demo,
        distance=reward.distance,
        references=demo_references(reward.demo, config.episode_length, seed=next(iter(seeds), 0)),
        options=options,
        variants=variants,
    )
