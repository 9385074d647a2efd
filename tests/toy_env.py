"""The fault-injection env of the registry, sweep and resume tests, registered from this module
alone: runs that fail in setup (``broken``) or whose process dies after a checkpoint
(``crash-once``), beside plain ones (``walk``, ``back``). ``examples/custom_env.py`` is the
documented example of an env of one's own.

A point on a line starts at 0 and moves by -0.25, 0 or +0.25 a step; the demonstration walks it
to 1 in four steps. The learner frame is the position (the observation's first entry), compared
with the Euclidean distance.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from seqreward.errors import UsageError
from seqreward.registry import EnvSpec, ReportSpec, register
from seqreward.training.run import Run

TASKS = {"walk": np.linspace(0.25, 1.0, 4)[:, None], "back": np.linspace(-0.25, -1.0, 4)[:, None]}
TASKS["broken"] = TASKS["walk"]  # its runs raise in setup (the sweep-failure test)
TASKS["crash-once"] = TASKS["walk"]  # its process dies after its first checkpoint, once
TASKS["fail-once"] = TASKS["walk"]  # its run raises after its first checkpoint, once


class LineEnv(gym.Env):
    """Observation ``[position, t / T]``; actions 0, 1, 2 move by -0.25, 0, +0.25."""

    def __init__(self, episode_length: int = 8) -> None:
        self.episode_length = episode_length
        self.observation_space = gym.spaces.Box(-10, 10, shape=(2,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(3)

    def reset(self, *, seed: int | None = None, options: Any = None):
        super().reset(seed=seed)
        self.position, self.t = 0.0, 0
        return self._obs(), {}

    def _obs(self) -> np.ndarray:
        return np.array([self.position, self.t / self.episode_length], dtype=np.float32)

    def step(self, action):
        self.position += 0.25 * (int(action) - 1)
        self.t += 1
        return self._obs(), 0.0, self.t >= self.episode_length, False, {}


@dataclass
class ToyConfig:
    """A toy run.

    Attributes:
        task: ``walk`` or ``back``.
        reward: a :data:`seqreward.METHODS` name.
        seed: RNG seed.
        steps: environment steps.
        n_envs: parallel envs.
        episode_length: steps per episode.
        eval_every: env steps between evaluations.
        checkpoint_every: env steps between checkpoints.
        threads: torch threads.
    """

    task: str = "walk"
    reward: str = "sdtw+"
    seed: int = 0
    steps: int = 256
    n_envs: int = 2
    episode_length: int = 8
    eval_every: int = 64
    checkpoint_every: int = 64
    threads: int = 1

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise UsageError(f"task must be one of {', '.join(TASKS)}, got {self.task!r}.")

    @property
    def rollout_steps(self) -> int:
        return self.n_envs * self.episode_length


def visited_in_order(positions: np.ndarray, demo: np.ndarray) -> float:
    """The fraction of demo positions reached (within 0.1) one after another."""
    matched = 0
    for p in positions:
        if matched < len(demo) and abs(p - demo[matched, 0]) < 0.1:
            matched += 1
    return matched / len(demo)


class ToyRun(Run):
    metric_fields = ("step", "success", "sequence_return")

    def setup(self) -> None:
        from seqreward.distance import euclidean_distance

        if self.config.task == "broken" and not Path(self.out / "fixed").exists():
            raise RuntimeError("the broken task's run fails")
        from seqreward.integration import SequenceReward

        self.demo = TASKS[self.config.task]
        self.reward_fn = SequenceReward(self.demo, euclidean_distance, self.config.reward)

    def make_venv(self):
        from stable_baselines3.common.vec_env import DummyVecEnv

        from seqreward.integration import EpisodeRewardVecEnv

        length = self.config.episode_length
        venv = DummyVecEnv([lambda: LineEnv(length)] * self.config.n_envs)
        return EpisodeRewardVecEnv(venv, self.reward_fn, frame_key=lambda obs, info: obs[:1])

    def save_checkpoint(self, model) -> None:
        super().save_checkpoint(model)
        marker = self.out / "crashed"
        if self.config.task == "crash-once" and not marker.exists():
            marker.write_text(str(model.num_timesteps))
            os._exit(1)  # a worker that dies (out of memory, a lost node) right after a checkpoint
        marker = self.out / "failed-once"
        if self.config.task == "fail-once" and not marker.exists():
            marker.write_text(str(model.num_timesteps))
            raise RuntimeError("the fail-once task's run fails after its first checkpoint")

    def algorithm(self):
        from stable_baselines3 import PPO

        return PPO

    def load_kwargs(self, venv) -> dict[str, Any]:
        return {"custom_objects": {"rollout_buffer_kwargs": {"episode_rewards": venv.ledger}}}

    def new_model(self, venv):
        from seqreward.integration import SequenceRolloutBuffer

        return self.algorithm()(
            "MlpPolicy",
            venv,
            n_steps=self.config.episode_length,
            batch_size=16,
            n_epochs=2,
            seed=self.config.seed,
            device="cpu",
            rollout_buffer_class=SequenceRolloutBuffer,
            rollout_buffer_kwargs={"episode_rewards": venv.ledger},
            tensorboard_log=str(self.out / "tb"),
        )

    def evaluate(self, model, step: int) -> dict[str, Any]:
        env = LineEnv(self.config.episode_length)
        obs, _ = env.reset(seed=0)
        positions = []
        for _ in range(self.config.episode_length):
            action, _ = model.predict(obs, deterministic=True)
            obs, *_ = env.step(action)
            positions.append(obs[0])
        frames = np.array(positions)[None, :, None]
        return {
            "step": step,
            "success": visited_in_order(np.array(positions), self.demo),
            "sequence_return": float(self.reward_fn(frames).sum()),
        }


register(
    EnvSpec(
        name="toy",
        summary="PPO on a point walking a line (the registry test's env)",
        config_class=ToyConfig,
        run_class=ToyRun,
        task_field="task",
        algos=("ppo",),
        algo_field=None,
        check_task=lambda task: ToyConfig(task=task),
        report=ReportSpec(metric="demo positions reached in order"),
    )
)
