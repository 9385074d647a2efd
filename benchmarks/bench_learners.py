"""Updates per second of the Meta-World learners on this machine, measured in the same run.

    .venv/bin/python benchmarks/bench_learners.py [--updates N]

The cost of an off-policy run here is its updates, not the simulator. This times N gradient
steps of each learner on Meta-World's shapes (40-d state, 4-d action) with random transitions:
the CPU sweep's CrossQ (critic 256, batch 256) and ORCA's DDPG (twin 1024 critics behind a
50-wide LayerNorm trunk, batch 512, 3-step returns), and prints the ratio and what a 1M-step run
at ORCA's update ratio (one update per two env steps) would take on one core.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np


class RandomStateEnv(gym.Env):
    """Meta-World's shapes, random observations, 63-step episodes."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (40,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self.observation_space.sample(), {}

    def step(self, action):
        self.t += 1
        return self.observation_space.sample(), 0.0, False, self.t >= 63, {}


def updates_per_second(model, batch_size: int, updates: int) -> float:
    model.learn(total_timesteps=batch_size + 64)  # fills the buffer; no update before it
    model.train(gradient_steps=updates, batch_size=batch_size)  # warm-up: SBX compiles per count
    start = time.perf_counter()
    model.train(gradient_steps=updates, batch_size=batch_size)
    return updates / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=100, help="gradient steps timed")
    args = parser.parse_args()
    import torch
    from sbx import CrossQ
    from stable_baselines3 import TD3

    from seqreward.training.ddpg import LayerNormTrunk

    torch.set_num_threads(1)
    env = RandomStateEnv()
    common = {"train_freq": 1, "gradient_steps": 0, "verbose": 0, "seed": 0}
    crossq = CrossQ(
        "MlpPolicy",
        env,
        batch_size=256,
        learning_starts=256,
        policy_kwargs={"net_arch": {"pi": [256, 256], "qf": [256, 256]}},
        **common,
    )
    ddpg = TD3(
        "MlpPolicy",
        env,
        batch_size=512,
        learning_starts=512,
        n_steps=3,
        gamma=0.9,
        policy_delay=1,
        device="cpu",
        policy_kwargs={
            "net_arch": [1024, 1024],
            "features_extractor_class": LayerNormTrunk,
            "features_extractor_kwargs": {"width": 50},
        },
        **common,
    )
    rates = {
        "CrossQ (critic 256, batch 256)": updates_per_second(crossq, 256, args.updates),
        "DDPG (ORCA: 1024, batch 512)": updates_per_second(ddpg, 512, args.updates),
    }
    print(f"{'learner':<32}{'updates/s':>10}{'1M steps at 1 update / 2 steps':>34}")
    for name, rate in rates.items():
        print(f"{name:<32}{rate:>10.1f}{500_000 / rate / 3600:>31.1f} h")
    ratio = rates["CrossQ (critic 256, batch 256)"] / rates["DDPG (ORCA: 1024, batch 512)"]
    print(f"CrossQ does {ratio:.1f}x the updates per second of ORCA's DDPG here")


if __name__ == "__main__":
    main()
