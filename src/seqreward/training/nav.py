"""Train PPO on 2D-Navigation with a sequence reward: ``seqreward train nav``.

A run directory holds everything needed to read, reproduce and plot the run::

    config.json      resolved NavConfig, command line, package versions
    metrics.csv      one row per evaluation: step, success, sequence_return, cells, ...
    tb/              TensorBoard events (SB3's losses + eval/success, eval/sequence_return)
    model.zip        the final PPO model
    trajectory.png   the final deterministic trajectory on the grid
    policy.gif       the same trajectory, step by step
    summary.json     final success, wall time, share of time spent computing rewards
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.io import atomic_write, save_figure, write_csv, write_json
from seqreward.training.common import configure_threads, run_record

METRIC_FIELDS = ["step", "success", "sequence_return", "cells", "wall_seconds"]


@dataclass
class NavConfig:
    """Everything that defines a navigation run (the paper's Table 1 and REFERENCE-FACTS).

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
        eval_every: environment steps between deterministic evaluation episodes (2,000).
        transform: reward transform; ``linear`` with ``max_cost`` = the grid's largest
            shortest-path distance (6) by default. Methods that follow a public release (ORCA,
            TemporalOT) keep their release's reward; set ``transform`` in ``reward_options``
            to change theirs.
        max_cost: the linear transform's scale; None = the grid's largest distance.
        reward_options: further :func:`seqreward.sequence_reward` options (e.g. ``gamma``).
        block_revisits: the release's rule that blocks moves into visited cells.
        observation: the policy's observation, ``onehot`` (cell and time step one-hot),
            ``coords`` or ``release`` (see :class:`~seqreward.envs.gridnav.GridNavEnv`).
        first_episode_scale: None (default: off) or the ORCA / TemporalOT releases' target
            (10): the first episode's return fixes the factor every reward is multiplied by
            (:class:`~seqreward.integration.SequenceReward`).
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
    transform: str = "linear"
    max_cost: float | None = None
    reward_options: dict[str, Any] = field(default_factory=dict)
    block_revisits: bool = False
    observation: str = "onehot"
    first_episode_scale: float | None = None
    threads: int = 1

    def __post_init__(self) -> None:
        from seqreward.envs.gridnav import OBSERVATIONS, parse_demo
        from seqreward.rewards import METHODS

        parse_demo(self.demo)  # raises UsageError naming the fix
        if self.observation not in OBSERVATIONS:
            raise UsageError(
                f"observation must be one of {', '.join(OBSERVATIONS)}, got {self.observation!r}."
            )
        if self.algo not in ("ppo", "dqn"):
            raise UsageError(f"algo must be ppo or dqn, got {self.algo!r}.")
        if self.reward not in METHODS:
            raise UsageError(
                f"unknown reward {self.reward!r}; valid rewards are {', '.join(METHODS)}."
            )
        names = ("steps", "episode_length", "n_envs", "n_epochs", "batch_size", "eval_every")
        for name in (*names, "rollout_episodes"):
            if int(getattr(self, name)) < 1:
                raise UsageError(f"{name} must be >= 1, got {getattr(self, name)}.")
        if not self.learning_rate > 0:
            raise UsageError(f"learning_rate must be > 0, got {self.learning_rate}.")
        for name in ("ent_coef", "vf_coef"):
            if not getattr(self, name) >= 0:
                raise UsageError(f"{name} must be >= 0, got {getattr(self, name)}.")
        if self.first_episode_scale is not None and not self.first_episode_scale > 0:
            raise UsageError(
                "first_episode_scale must be None (off) or a positive target (10 in the "
                f"releases), got {self.first_episode_scale!r}."
            )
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


def sequence_reward_fn(config: NavConfig):
    """The run's :class:`~seqreward.integration.SequenceReward` over grid cells."""
    from seqreward.envs.gridnav import grid_distance, parse_demo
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


def train_nav(config: NavConfig, out: str | Path, progress: bool = True) -> dict[str, Any]:
    """Train one policy (PPO or DQN) and write the run directory ``out``. Returns the summary."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import DummyVecEnv
    from tqdm.auto import tqdm

    from seqreward.envs.gridnav import GridNavEnv, parse_demo, visited_in_order
    from seqreward.integration import EpisodeRewardVecEnv, SequenceRolloutBuffer

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    demo = parse_demo(config.demo)
    reward_fn = sequence_reward_fn(config)
    configure_threads(config.threads)
    set_random_seed(config.seed)
    write_json(out / "config.json", run_record("nav", config))

    def make_env() -> GridNavEnv:
        return GridNavEnv(
            config.episode_length, config.block_revisits, demo, observation=config.observation
        )

    venv = EpisodeRewardVecEnv(DummyVecEnv([make_env] * config.n_envs), reward_fn, frame_key="cell")
    venv.seed(config.seed)
    common = {
        "learning_rate": config.learning_rate,
        "batch_size": config.batch_size,
        "gamma": config.gamma,
        "tensorboard_log": str(out / "tb"),
        "seed": config.seed,
        "device": "cpu",
        "verbose": 0,
    }
    if config.algo == "ppo":
        model = PPO(
            "MlpPolicy",
            venv,
            n_steps=config.episode_length * config.rollout_episodes,
            n_epochs=config.n_epochs,
            ent_coef=entropy_weight(config, 0),
            vf_coef=config.vf_coef,
            gae_lambda=config.gae_lambda,
            normalize_advantage=config.normalize_advantage,
            rollout_buffer_class=SequenceRolloutBuffer,
            rollout_buffer_kwargs={"episode_rewards": venv.ledger},
            **common,
        )
    else:
        from stable_baselines3 import DQN

        from seqreward.integration import SequenceReplayBuffer

        model = DQN(
            "MlpPolicy",
            venv,
            buffer_size=min(config.steps, 1_000_000),
            learning_starts=config.dqn_learning_starts,
            train_freq=(config.episode_length, "step"),
            gradient_steps=config.episode_length,
            target_update_interval=config.dqn_target_update,
            exploration_fraction=config.dqn_exploration_fraction,
            exploration_final_eps=config.dqn_final_eps,
            replay_buffer_class=SequenceReplayBuffer,
            replay_buffer_kwargs={"episode_rewards": venv.ledger},
            **common,
        )
    eval_env = make_env()
    rows: list[dict[str, Any]] = []
    started = time.perf_counter()

    def evaluate(step: int) -> dict[str, Any]:
        obs, _ = eval_env.reset()
        cells = []
        for _ in range(config.episode_length):
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = eval_env.step(int(action))
            cells.append(info["cell"])
            if terminated or truncated:
                break
        row = {
            "step": step,
            "success": visited_in_order(cells, demo),
            "sequence_return": float(reward_fn(np.array([cells]))[0].sum()),
            "cells": " ".join(f"{r},{c}" for r, c in cells),
            "wall_seconds": round(time.perf_counter() - started, 3),
        }
        rows.append(row)
        return row

    class Evaluate(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next_eval = config.eval_every
            self.bar = tqdm(
                total=config.steps,
                disable=not progress,
                desc=f"{config.demo} {config.reward} s{config.seed}",
                unit="step",
                leave=False,
            )

        def _on_rollout_start(self) -> None:
            if config.algo == "ppo":
                self.model.ent_coef = entropy_weight(config, self.num_timesteps)

        def _on_step(self) -> bool:
            self.bar.update(self.training_env.num_envs)
            if self.num_timesteps >= self.next_eval:
                row = evaluate(self.num_timesteps)
                self.logger.record("eval/success", row["success"])
                self.logger.record("eval/sequence_return", row["sequence_return"])
                self.bar.set_postfix(success=f"{row['success']:.2f}")
                self.next_eval += config.eval_every
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    callback = Evaluate()
    model.learn(total_timesteps=config.steps, callback=callback, tb_log_name=config.algo)
    if not rows or rows[-1]["step"] != model.num_timesteps:
        evaluate(model.num_timesteps)
    wall = time.perf_counter() - started

    model.save(out / "model.zip")
    write_csv(out / "metrics.csv", rows, METRIC_FIELDS)
    final_cells = [tuple(int(v) for v in c.split(",")) for c in rows[-1]["cells"].split()]
    write_trajectory_media(out, final_cells, demo, title=f"{config.reward} on {config.demo}")
    summary = {
        "demo": config.demo,
        "reward": config.reward,
        "algo": config.algo,
        "seed": config.seed,
        "steps": int(model.num_timesteps),
        "final_success": rows[-1]["success"],
        "final_cells": rows[-1]["cells"],
        "wall_seconds": round(wall, 2),
        "reward_seconds": round(venv.ledger.seconds, 3),
        "reward_share": round(venv.ledger.seconds / wall, 4),
        "steps_per_second": round(model.num_timesteps / wall, 1),
    }
    write_json(out / "summary.json", summary)
    venv.close()
    return summary


def write_trajectory_media(
    out: Path, cells: list[tuple[int, int]], demo: tuple, title: str = ""
) -> None:
    """``trajectory.png`` (the whole path) and ``policy.gif`` (one frame per step)."""
    import imageio.v3 as iio
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seqreward.envs.gridnav import START, render_grid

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
    """The rows of a run's ``metrics.csv``, numbers parsed."""
    import csv

    with (Path(run_dir) / "metrics.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        row["step"] = int(row["step"])
        row["success"] = float(row["success"])
        row["sequence_return"] = float(row["sequence_return"])
    return rows


def load_summary(run_dir: str | Path) -> dict[str, Any] | None:
    path = Path(run_dir) / "summary.json"
    return json.loads(path.read_text()) if path.is_file() else None
