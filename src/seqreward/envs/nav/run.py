"""Train PPO on 2D-Navigation with a sequence reward: ``seqreward train nav``.

A run directory holds everything needed to read, reproduce and plot the run::

    config.json      resolved NavConfig, command line, package versions
    metrics.csv      one row per evaluation: step, success, sequence_return, cells, ...
    tb/              TensorBoard events (SB3's losses + eval/success, eval/sequence_return)
    model.zip        the final PPO model
    trajectory.png   the final deterministic trajectory on the grid
    policy.gif       the same trajectory, step by step
    summary.json     final/best/last3 success, the final path, wall time, reward share
    checkpoint/      model, DQN's replay buffer, RNG states: ``NavRun(...).run(resume=True)``

(:class:`~seqreward.training.run.Run`'s lifecycle, shared with every env).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from seqreward.errors import UsageError
from seqreward.io import atomic_write, save_figure
from seqreward.training.common import AUTO_REWARD, check_config_fields
from seqreward.training.run import Run, RunConfig

METRIC_FIELDS = ["step", "success", "sequence_return", "cells"]


@dataclass
class NavConfig:
    """Everything that defines a navigation run (the paper's Table 1 and the release:
    sources.md in the documentation, "2D-Navigation").

    Attributes:
        demo: demo name (``constant-pace``, ``variable-pace``), cells ``"0,3 2,3"`` or a file.
        reward: a :data:`seqreward.METHODS` name.
        seed: RNG seed of PPO, torch and numpy (9 in the paper).
        steps: total environment steps (100k).
        episode_length: steps per episode (8).
        n_envs: parallel envs (8); PPO's ``n_steps`` equals ``episode_length``.
        learning_rate, n_epochs, batch_size, gamma, ent_coef, vf_coef, gae_lambda,
            normalize_advantage: PPO settings.
        algo: ``ppo`` (the paper's) or ``dqn`` (a value-based learner through
            :class:`~seqreward.integration.SequenceReplayBuffer`: one gradient step per env step,
            trained at each episode end, batch ``batch_size``, ``learning_rate``, ``gamma``).
        dqn_exploration_fraction, dqn_final_eps, dqn_learning_starts, dqn_target_update: DQN's
            epsilon decays linearly from 1 to ``dqn_final_eps`` over this fraction of
            ``steps``; steps before learning; steps between target-network updates.
        ent_coef_schedule: optional piecewise-constant entropy weight over training,
            ``[[fraction, ent_coef], ...]`` with fractions of ``steps`` starting at 0 (e.g.
            ``[[0, 0.1], [0.6, 0.02]]``); replaces ``ent_coef`` when given.
        rollout_episodes: episodes per env per PPO rollout (``n_steps`` = this x
            ``episode_length``).
        eval_every: environment steps between deterministic evaluation episodes (2,000); each
            evaluation happens at the first rollout boundary past its step.
        late_evals: extra evaluations spread evenly over the last ``eval_every`` steps (0).
        checkpoint_every: env steps between checkpoints (rounded up to whole rollouts).
        transform: reward transform; ``linear`` with ``max_cost`` = the grid's largest
            shortest-path distance (6) by default. Methods that follow a public release (ORCA,
            TemporalOT) keep their release's reward; set ``transform`` in ``reward_options``
            to change theirs.
        max_cost: the linear transform's scale; None = the grid's largest distance.
        reward_options: further :func:`seqreward.sequence_reward` options (e.g. ``gamma``).
        block_revisits: the release's rule that blocks moves into visited cells.
        observation: the policy's observation, ``onehot`` (cell and time step one-hot),
            ``coords`` or ``release`` (see :class:`~seqreward.envs.nav.env.GridNavEnv`).
        first_episode_scale: None (default: off) or the ORCA / TemporalOT releases' target
            (10): the first episode's return fixes the factor every reward is multiplied by
            (:class:`~seqreward.integration.SequenceReward`).
        env_reward_weight: the gridworld's own reward (0 at every step) added to the sequence
            reward at this weight.
        threads: torch and numba threads (1 keeps small nets fast, runs reproducible, and lets
            parallel runs share the cores).
    """

    demo: str = "constant-pace"
    reward: str = "sdtw+"
    seed: int = 9
    steps: int = 100_000
    algo: str = "ppo"
    episode_length: int = 8
    n_envs: int = 8
    learning_rate: float = 2.5e-4
    n_epochs: int = 10
    batch_size: int = 64
    gamma: float = 0.99
    ent_coef: float = 0.25
    vf_coef: float = 1.0
    gae_lambda: float = 0.95
    normalize_advantage: bool = True
    ent_coef_schedule: list[list[float]] | None = None
    rollout_episodes: int = 1
    dqn_exploration_fraction: float = 0.5
    dqn_final_eps: float = 0.02
    dqn_learning_starts: int = 2_000
    dqn_target_update: int = 2_000
    eval_every: int = 2_000
    late_evals: int = 0
    checkpoint_every: int = 10_000
    transform: str = "linear"
    max_cost: float | None = None
    reward_options: dict[str, Any] = field(default_factory=dict)
    block_revisits: bool = False
    observation: str = "onehot"
    first_episode_scale: float | None = None
    threads: int = 1
    env_reward_weight: float = 0.0

    #: Fields that must be >= 1 (POSITIVE) and >= 0 (NON_NEGATIVE), every run's among them:
    #: :func:`~seqreward.training.common.check_config_fields` checks them.
    POSITIVE: ClassVar[tuple[str, ...]] = (
        *RunConfig.POSITIVE,
        "episode_length",
        "n_envs",
        "n_epochs",
        "batch_size",
        "rollout_episodes",
    )
    NON_NEGATIVE: ClassVar[tuple[str, ...]] = (
        *RunConfig.NON_NEGATIVE,
        "ent_coef",
        "vf_coef",
        "late_evals",
    )
    #: The learner's fields: `seqreward diagnose nav`, which trains nothing, has no flag for them.
    LEARNER_FIELDS: ClassVar[tuple[str, ...]] = (
        *("algo", "batch_size", "checkpoint_every", "dqn_exploration_fraction", "dqn_final_eps"),
        *("dqn_learning_starts", "dqn_target_update", "ent_coef", "ent_coef_schedule"),
        *("eval_every", "gae_lambda", "gamma", "late_evals", "learning_rate", "n_envs"),
        *("n_epochs", "normalize_advantage", "rollout_episodes", "steps", "threads", "vf_coef"),
    )

    @classmethod
    def valid_rewards(cls) -> tuple[str, ...]:
        """The names ``reward`` takes."""
        from seqreward.rewards import METHODS

        return (*METHODS, AUTO_REWARD)

    def __post_init__(self) -> None:
        from seqreward.envs.nav.env import OBSERVATIONS, parse_demo
        from seqreward.training.common import check_reward_name

        parse_demo(self.demo)  # raises UsageError naming the fix
        if self.observation not in OBSERVATIONS:
            raise UsageError(
                f"observation must be one of {', '.join(OBSERVATIONS)}, got {self.observation!r}."
            )
        if self.algo not in ("ppo", "dqn"):
            raise UsageError(f"algo must be ppo or dqn, got {self.algo!r}.")
        check_reward_name(self.reward, self.valid_rewards())
        check_config_fields(self)  # POSITIVE, NON_NEGATIVE, learning_rate, first_episode_scale
        if self.ent_coef_schedule is not None:
            schedule = [tuple(map(float, point)) for point in self.ent_coef_schedule]
            pairs = all(len(point) == 2 for point in schedule)
            fractions = [point[0] for point in schedule]
            if (
                not schedule
                or not pairs
                or fractions[0] != 0
                or fractions != sorted(fractions)
                or any(point[-1] < 0 for point in schedule)
            ):
                raise UsageError(
                    "ent_coef_schedule must be [[fraction, ent_coef], ...] with fractions "
                    f"increasing from 0 and ent_coef >= 0, e.g. [[0, 0.1], [0.6, 0.02]]; got "
                    f"{self.ent_coef_schedule!r}."
                )
        if self.steps < self.episode_length * self.n_envs:
            raise UsageError(
                f"steps={self.steps} is less than one rollout "
                f"(episode_length * n_envs = {self.episode_length * self.n_envs})."
            )

    @property
    def rollout_steps(self) -> int:
        """Env steps of one rollout of whole episodes (PPO: ``rollout_episodes`` per env)."""
        episodes = self.rollout_episodes if self.algo == "ppo" else 1
        return self.n_envs * self.episode_length * episodes


def sequence_reward_fn(config: NavConfig):
    """The run's :class:`~seqreward.integration.SequenceReward` over grid cells."""
    from seqreward.envs.nav.env import grid_distance, parse_demo
    from seqreward.integration import SequenceReward
    from seqreward.rewards import METHODS

    distance = grid_distance()
    max_cost = config.max_cost if config.max_cost is not None else distance.max_cost
    options = dict(config.reward_options)
    if not METHODS[config.reward].release:  # ORCA and TemporalOT keep their release's reward
        options["transform"] = config.transform
    if options.get("transform") == "linear":
        options["max_cost"] = max_cost
    return SequenceReward(
        parse_demo(config.demo),
        distance,
        config.reward,
        first_episode_scale=config.first_episode_scale,
        **options,
    )


#: The paper's literal setting (``--paper-settings``): its Table 1 PPO hyperparameters with the
#: observation of the authors' release (``(row, col)`` one step late, no time step), which the
#: paper does not state. Our default differs only in the observation (one-hot cell and time).
PAPER_SETTINGS: dict[str, Any] = {
    "observation": "release",
    "steps": 100_000,
    "episode_length": 8,
    "n_envs": 8,
    "learning_rate": 2.5e-4,
    "n_epochs": 10,
    "batch_size": 64,
    "gamma": 0.99,
    "ent_coef": 0.25,
    "vf_coef": 1.0,
    "transform": "linear",
}


def entropy_weight(config: NavConfig, step: int) -> float:
    """PPO's entropy coefficient at environment step ``step`` (``ent_coef_schedule`` if set)."""
    if config.ent_coef_schedule is None:
        return config.ent_coef
    fraction = step / config.steps
    return float([v for f, v in config.ent_coef_schedule if f <= fraction][-1])


class NavRun(Run):
    """One 2D-Navigation run (PPO or DQN), resumable (:class:`~seqreward.training.run.Run`)."""

    metric_fields = METRIC_FIELDS

    def setup(self) -> None:
        from seqreward.envs.nav.env import parse_demo

        self.demo = parse_demo(self.config.demo)
        self.reward_fn = sequence_reward_fn(self.config)
        self.eval_env = self._make_env()

    def _make_env(self):
        from seqreward.envs.nav.env import GridNavEnv

        c = self.config
        return GridNavEnv(c.episode_length, c.block_revisits, self.demo, observation=c.observation)

    def make_venv(self):
        from stable_baselines3.common.vec_env import DummyVecEnv

        from seqreward.integration import EpisodeRewardVecEnv

        venv = DummyVecEnv([self._make_env] * self.config.n_envs)
        return EpisodeRewardVecEnv(venv, self.reward_fn, frame_key="cell")

    def algorithm(self) -> type:
        from stable_baselines3 import DQN, PPO

        return PPO if self.config.algo == "ppo" else DQN

    def load_kwargs(self, venv) -> dict[str, Any]:
        if self.config.algo != "ppo":
            return {}
        return {"custom_objects": {"rollout_buffer_kwargs": {"episode_rewards": venv.ledger}}}

    def new_model(self, venv):
        from seqreward.integration import SequenceReplayBuffer, SequenceRolloutBuffer

        c = self.config
        common = {
            "learning_rate": c.learning_rate,
            "batch_size": c.batch_size,
            "gamma": c.gamma,
            "tensorboard_log": str(self.out / "tb"),
            "seed": c.seed,
            "device": "cpu",
            "verbose": 0,
        }
        if c.algo == "ppo":
            return self.algorithm()(
                "MlpPolicy",
                venv,
                n_steps=c.episode_length * c.rollout_episodes,
                n_epochs=c.n_epochs,
                ent_coef=entropy_weight(c, 0),
                vf_coef=c.vf_coef,
                gae_lambda=c.gae_lambda,
                normalize_advantage=c.normalize_advantage,
                rollout_buffer_class=SequenceRolloutBuffer,
                rollout_buffer_kwargs={"episode_rewards": venv.ledger},
                **common,
            )
        return self.algorithm()(
            "MlpPolicy",
            venv,
            buffer_size=min(c.steps, 1_000_000),
            learning_starts=c.dqn_learning_starts,
            train_freq=(c.episode_length, "step"),
            gradient_steps=c.episode_length,
            target_update_interval=c.dqn_target_update,
            exploration_fraction=c.dqn_exploration_fraction,
            exploration_final_eps=c.dqn_final_eps,
            replay_buffer_class=SequenceReplayBuffer,
            replay_buffer_kwargs={"episode_rewards": venv.ledger},
            **common,
        )

    def replay_capacity(self) -> int | None:
        return min(self.config.steps, 1_000_000) if self.config.algo == "dqn" else None

    def callbacks(self) -> list:
        from stable_baselines3.common.callbacks import BaseCallback

        config = self.config

        class EntropySchedule(BaseCallback):
            def _on_rollout_start(self) -> None:
                if config.algo == "ppo":
                    self.model.ent_coef = entropy_weight(config, self.num_timesteps)

            def _on_step(self) -> bool:
                return True

        return [EntropySchedule()]

    def evaluate(self, model, step: int) -> dict[str, Any]:
        """One deterministic episode: ordered success (every demo cell visited in order)."""
        from seqreward.envs.nav.env import visited_in_order

        obs, _ = self.eval_env.reset()
        cells = []
        for _ in range(self.config.episode_length):
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = self.eval_env.step(int(action))
            cells.append(info["cell"])
            if terminated or truncated:
                break
        return {
            "step": step,
            "success": visited_in_order(cells, self.demo),
            "sequence_return": float(self.reward_fn(np.array([cells]))[0].sum()),
            "cells": " ".join(f"{r},{c}" for r, c in cells),
        }

    def summary_extra(self, model) -> dict[str, Any]:
        return {"final_cells": self.rows[-1]["cells"]}

    def write_media(self, model) -> None:
        cells = [tuple(int(v) for v in c.split(",")) for c in self.rows[-1]["cells"].split()]
        c = self.config
        write_trajectory_media(self.out, cells, self.demo, title=f"{c.reward} on {c.demo}")


def write_trajectory_media(
    out: Path, cells: list[tuple[int, int]], demo: tuple, title: str = ""
) -> None:
    """``trajectory.png`` (the whole path) and ``policy.gif`` (one frame per step)."""
    import imageio.v3 as iio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seqreward.envs.nav.env import START, render_grid

    path = [START, *cells]
    fig, ax = plt.subplots(figsize=(4, 2.8))
    ax.imshow(render_grid(path, demo, cell_px=64))
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    save_figure(out / "trajectory.png", fig, dpi=100)
    plt.close(fig)
    frames = [render_grid(path[: k + 1], demo) for k in range(len(path))]
    atomic_write(out / "policy.gif", lambda tmp: iio.imwrite(tmp, frames, duration=400, loop=0))


def load_metrics(run_dir: str | Path) -> list[dict[str, Any]]:
    """The rows of a run's ``metrics.csv``: ``step`` an int, ``success`` and
    ``sequence_return`` floats, ``cells`` the path (``"r,c r,c ..."``)."""
    from seqreward.experiments.run_files import read_run

    rows = [dict(row) for row in read_run(run_dir).metrics]
    for row in rows:
        row["step"] = int(row["step"])
        row["success"] = float(row["success"])
        row["sequence_return"] = float(row["sequence_return"])
    return rows


def load_summary(run_dir: str | Path) -> dict[str, Any] | None:
    path = Path(run_dir) / "summary.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _through(cells, start) -> list[tuple[int, int]]:
    """Shortest paths through ``cells`` in order from ``start``, moves tried in
    :data:`~seqreward.envs.nav.env.ACTIONS` order: the cell after each move."""
    from seqreward.distance.grid import shortest_path
    from seqreward.envs.nav.env import ACTIONS, free_cells

    free = free_cells()
    path, here = [], start
    for cell in cells:
        path += shortest_path(free, here, tuple(cell), ACTIONS[:4])
        here = tuple(cell)
    return path


def diagnosis_setup(config: NavConfig, seeds=(), policy_runs=(), progress: bool = False):
    """What ``seqreward diagnose nav`` scores (:class:`~seqreward.diagnosis.EnvDiagnosis`):
    episodes a learner can walk (one move per step from the start cell, the cell after each
    step as its frame), ``episode_length`` steps each. True: shortest paths through the demo's
    cells in order, then staying. Failing: the same path stopped after 25/50/75% of its moves
    or never leaving the start (kind ``stops``); the demo's cells in reverse order
    (``reversed``); the paper's Prop. 3 adversary, which reaches the second-to-last demo cell,
    stays, and makes one move towards the last at the final step (``stalls``); the last cell
    reached with the earlier ones skipped. ``seeds`` and ``policy_runs`` are not used (the
    grid has no placements; learned policies are not scored here)."""
    from seqreward.diagnosis import EnvDiagnosis, Reference
    from seqreward.diagnosis.core import config_rewards
    from seqreward.envs.nav.env import START

    if policy_runs:
        raise UsageError(
            "seqreward diagnose nav scores no trained policies (--policy-runs is Meta-World's); "
            "drop it, or hold a trained run's episodes against the demo with seqreward inspect."
        )

    reward = sequence_reward_fn(config)
    demo = [tuple(int(v) for v in cell) for cell in reward.demo]
    steps = config.episode_length

    def episode(path: list[tuple[int, int]], name: str, role: str, kind: str = "") -> Reference:
        cells = (path + [path[-1] if path else START] * steps)[:steps]
        return Reference(name, np.array(cells, dtype=np.intp)[None], role, kind)

    true = _through(demo, START)
    refs = [episode(true, "true", "true")]
    for share in (0.25, 0.5, 0.75):
        refs.append(
            episode(true[: round(share * len(true))], f"stops at {share:.0%}", "fails", "stops")
        )
    refs.append(episode([], "never moves", "fails", "stops"))
    refs.append(episode(_through(demo[::-1], START), "reversed", "fails", "reversed"))
    if len(demo) >= 2:
        before = _through(demo[:-1], START)
        last_move = _through([demo[-1]], demo[-2])[:1]
        stall = (before + [before[-1]] * steps)[: steps - 1] + last_move
        refs.append(episode(stall, "stalls before the end", "fails", "stalls"))
        refs.append(episode(_through(demo[-1:], START), "skips to the last cell", "fails"))
    options, variants = config_rewards(config, sequence_reward_fn)
    return EnvDiagnosis(
        demo=np.asarray(reward.demo),
        distance=reward.distance,
        references=refs,
        options=options,
        variants=variants,
    )
