"""Bring your own environment: a 2-D point mass trained with SAC (or CrossQ) on a sequence
reward, from nothing to a report, in one file to read top to bottom.

    PYTHONPATH=src python examples/custom_env.py --out runs/pointmass

(``PYTHONPATH=src`` for a checkout without ``pip install -e .``.) It defines the env (1), a
hand-made demonstration per task (2), the run's config (3) and its :class:`Run` with every hook
it must define (4), registers the env (5), trains a two-task sweep (6) and writes the report
(7). The command line knows the env too once this folder is on ``PYTHONPATH`` and the module is
named in ``SEQREWARD_ENV_MODULES`` (the ``seqreward`` script does not look in the working
directory)::

    PYTHONPATH=src:examples SEQREWARD_ENV_MODULES=custom_env seqreward train pointmass \\
        --task arc --steps 3000
    PYTHONPATH=src:examples seqreward report runs/pointmass

(``report`` needs no variable: each run directory records the module that registered its env.)
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from seqreward.distance import euclidean_distance
from seqreward.errors import UsageError
from seqreward.integration import EpisodeRewardVecEnv, SequenceReplayBuffer, SequenceReward
from seqreward.registry import EnvSpec, ReportSpec, register
from seqreward.training.run import Run, RunConfig

# -- 1. the environment ---------------------------------------------------------------------
# Any gymnasium env works. This one is a point on the plane that starts at the origin and moves
# by up to 0.1 per step along each axis; an episode is a fixed number of steps. The env's own
# reward is 0: the sequence reward is all the learner gets (an env reward would be added to it,
# see the README). Each step puts the learner *frame* -- what the demo is compared with, here the
# position -- in ``info["frame"]``.


class PointMass(gym.Env):
    """Observation ``[x, y, t / T]``; action ``(dx, dy)`` in [-1, 1]^2, scaled by 0.1."""

    def __init__(self, episode_length: int = 25) -> None:
        self.episode_length = episode_length
        self.observation_space = gym.spaces.Box(-5.0, 5.0, shape=(3,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: Any = None):
        super().reset(seed=seed)
        self.position, self.t = np.zeros(2), 0
        return self._obs(), {"frame": self.position.copy()}

    def _obs(self) -> np.ndarray:
        return np.array([*self.position, self.t / self.episode_length], dtype=np.float32)

    def step(self, action):
        self.position = self.position + 0.1 * np.clip(action, -1.0, 1.0)
        self.t += 1
        done = self.t >= self.episode_length
        return self._obs(), 0.0, done, False, {"frame": self.position.copy()}


# -- 2. the demonstrations ------------------------------------------------------------------
# A demonstration is (M, D) frames in the space of the learner's frames: here 20 positions, made
# by hand (in practice: ``np.load("demo.npy")`` of a recorded episode). M need not be the
# episode length. One demo per task.

_s = np.linspace(0.0, 1.0, 20)
TASKS: dict[str, np.ndarray] = {
    "line": np.stack([1.5 * _s, np.zeros_like(_s)], axis=1),  # straight to (1.5, 0)
    "arc": np.stack([np.sin(_s * np.pi / 2), 1 - np.cos(_s * np.pi / 2)], axis=1),  # a quarter
}


def check_task(task: str) -> str:
    """The registry calls this before a sweep starts: an unknown task fails there."""
    if task not in TASKS:
        raise UsageError(f"unknown pointmass task {task!r}; tasks are {', '.join(TASKS)}.")
    return task


# -- 3. the config --------------------------------------------------------------------------
# A dataclass: each field is a ``seqreward train pointmass --FIELD`` flag and a key a sweep file
# may set; the ``Attributes:`` section below is their --help. ``RunConfig`` brings the fields
# every run reads (reward, seed, steps, eval_every, checkpoint_every, threads); an env adds its
# task field, its settings and ``rollout_steps`` (env steps of one rollout of whole episodes:
# runs checkpoint and evaluate between rollouts, so no episode is ever split).


@dataclass
class PointMassConfig(RunConfig):
    """A point-mass run.

    Attributes:
        task: ``line`` or ``arc``.
        algo: ``sac`` (Stable-Baselines3) or ``crossq`` (SBX, needs ``pip install sbx-rl``).
        n_envs: parallel envs.
        episode_length: steps per episode.
        learning_starts: random steps before the first update (whole episodes of every env).
        success_radius: how close a demo frame must be reached to count for success.
    """

    task: str = "line"
    algo: str = "sac"
    steps: int = 3_000
    eval_every: int = 500
    checkpoint_every: int = 1_000
    n_envs: int = 2
    episode_length: int = 25
    learning_starts: int = 200
    success_radius: float = 0.15

    def __post_init__(self) -> None:  # bad input fails here, as a one-line error
        check_task(self.task)
        if self.algo not in ("sac", "crossq"):
            raise UsageError(f"algo must be sac or crossq, got {self.algo!r}.")

    @property
    def rollout_steps(self) -> int:
        return self.n_envs * self.episode_length


# -- 4. the run -----------------------------------------------------------------------------
# ``Run`` owns the run directory, checkpoints, ``--resume``, evaluation schedule and summary;
# an env defines five hooks (the registry refuses a Run that lacks one) and lists its metrics.


def in_order_success(positions: np.ndarray, demo: np.ndarray, radius: float) -> float:
    """The fraction of demo frames reached (within ``radius``) one after another."""
    matched = 0
    for p in positions:
        if matched < len(demo) and np.linalg.norm(p - demo[matched]) < radius:
            matched += 1
    return matched / len(demo)


class PointMassRun(Run):
    # metrics.csv's columns: what ``evaluate`` returns ("step" and "success" are required).
    metric_fields = ("step", "success", "sequence_return", "final_distance")

    def setup(self) -> None:
        """Why: the reward must exist before the env that scores episodes with it."""
        self.demo = TASKS[self.config.task]
        self.reward_fn = SequenceReward(self.demo, euclidean_distance, self.config.reward)

    def make_venv(self) -> EpisodeRewardVecEnv:
        """Why: ``EpisodeRewardVecEnv`` records each step's frame and scores every finished
        episode; the run reads its ``ledger`` (the sequence rewards, filed by episode)."""
        from stable_baselines3.common.vec_env import DummyVecEnv

        length = self.config.episode_length
        venv = DummyVecEnv([lambda: PointMass(length)] * self.config.n_envs)
        return EpisodeRewardVecEnv(venv, self.reward_fn, frame_key="frame")

    def algorithm(self) -> type:
        """Why: a resumed run loads its checkpoint with this class."""
        if self.config.algo == "crossq":
            from sbx import CrossQ

            return CrossQ
        from stable_baselines3 import SAC

        return SAC

    def new_model(self, venv: EpisodeRewardVecEnv) -> Any:
        """Why: the run's own model, with the buffer that adds each step's sequence reward
        (``SequenceReplayBuffer`` on the venv's ledger) and one gradient step per env step."""
        c = self.config
        return self.algorithm()(
            "MlpPolicy",
            venv,
            learning_starts=c.learning_starts,
            train_freq=(c.episode_length, "step"),  # update after whole episodes
            gradient_steps=c.episode_length * c.n_envs,
            batch_size=128,
            replay_buffer_class=SequenceReplayBuffer,
            replay_buffer_kwargs={"episode_rewards": venv.ledger},
            policy_kwargs={"net_arch": [64, 64]},
            tensorboard_log=str(self.out / "tb"),
            seed=c.seed,
            device="cpu",
            verbose=0,
        )

    def evaluate(self, model: Any, step: int) -> dict[str, Any]:
        """Why: the report analyses ``success``; one deterministic episode, scored in order."""
        env = PointMass(self.config.episode_length)
        obs, info = env.reset(seed=0)
        positions = []
        for _ in range(self.config.episode_length):
            action, _ = model.predict(obs, deterministic=True)
            obs, _, _, _, info = env.step(action)
            positions.append(info["frame"])
        path = np.array(positions)
        return {
            "step": step,
            "success": in_order_success(path, self.demo, self.config.success_radius),
            "sequence_return": float(self.reward_fn(path[None]).sum()),
            "final_distance": float(np.linalg.norm(path[-1] - self.demo[-1])),
        }


# -- 5. the registration --------------------------------------------------------------------
# One EnvSpec: the name (given once: ``train pointmass``, ``env: pointmass``), the config, the
# run, the algorithms and the task check. Registering at import is what makes the env exist for
# ``seqreward`` commands (SEQREWARD_ENV_MODULES=custom_env) and for sweep worker processes.

register(
    EnvSpec(
        name="pointmass",
        summary="SAC / CrossQ on a 2-D point mass (examples/custom_env.py)",
        config_class=PointMassConfig,
        run_class=PointMassRun,
        algos=("sac", "crossq"),
        algo_field="algo",
        check_task=check_task,
        report=ReportSpec(metric="demo positions reached in order"),
    )
)


# -- 6. a two-task sweep, and 7. the report -------------------------------------------------


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="runs/pointmass", help="sweep directory")
    parser.add_argument("--steps", type=int, default=3_000, help="env steps per run")
    parser.add_argument("--rewards", nargs="+", default=["sdtw+", "ot"], help="reward methods")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="seeds per cell")
    parser.add_argument("--algo", default="sac", choices=["sac", "crossq"])
    parser.add_argument("--reps", type=int, default=2_000, help="bootstrap resamples")
    args = parser.parse_args(argv)

    from seqreward.experiments.report import write_report
    from seqreward.experiments.sweep import run_sweep, sweep_from_mapping

    # 6. The same mapping a sweep YAML file holds (``seqreward sweep FILE --out DIR``): every
    # task x reward x seed, each run in DIR/runs/<task>/<reward>/<algo>-seed<k>/ (its config,
    # metrics, summary, checkpoint, model). Finished runs are skipped when run again.
    half = max(args.steps // 2, 1)
    sweep = sweep_from_mapping(
        {
            "env": "pointmass",
            "tasks": list(TASKS),
            "rewards": args.rewards,
            "seeds": args.seeds,
            "steps": args.steps,
            "algo": args.algo,
            # any other config field, the same for every run:
            "eval_every": half,
            "checkpoint_every": half,
            "learning_starts": min(200, half),  # updates start within a short budget too
        }
    )
    for result in run_sweep(sweep, args.out, workers=1, progress=False):
        summary = result.summary or {}
        print(f"{result.run.label}: {result.status}, success {summary.get('final_success')}")

    # 7. The report: per-task means with bootstrap CIs, IQM and probability of improvement
    # over tasks x seeds, learning curves, an HTML page.
    written = write_report(args.out, reps=args.reps, reference=args.rewards[0])
    print("wrote " + ", ".join(str(path) for path in written.values()))
    print(Path(written["report.md"]).read_text().split("\n## Compute")[0])


if __name__ == "__main__":
    main()
