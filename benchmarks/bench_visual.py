"""Visual-encoder speed on this machine: encoder frames/s (fp32 vs bf16, against a ResNet-18 of
the same input in the same run) and the encoder's share of one SAC rollout trained from pixels.

    .venv/bin/python benchmarks/bench_visual.py [--threads 2]

A SAC rollout here is what ``seqreward train humanoid`` does per rollout: 8 envs x 120 steps,
120 gradient steps; from pixels it also renders 960 frames and encodes them at episode end.
"""

from __future__ import annotations

import argparse
import time

import torch

from bench_matching import best_time  # the benchmarks' one timing helper
from seqreward.visual.encoder import EncoderSpec, JointPredictor, VisualEncoder
from seqreward.visual.train import throughput


def sac_rollout_seconds(threads: int) -> tuple[float, float]:
    """(seconds of 960 env steps + 120 SAC updates, seconds to render 960 frames at 128 px)."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import DummyVecEnv

    from seqreward.envs.humanoid import HumanoidSequenceEnv

    torch.set_num_threads(threads)
    venv = DummyVecEnv([lambda: HumanoidSequenceEnv()] * 8)
    model = SAC(
        "MlpPolicy",
        venv,
        learning_starts=960,
        train_freq=(120, "step"),
        gradient_steps=120,
        batch_size=256,
        device="cpu",
        verbose=0,
        seed=0,
    )
    model.learn(960)  # fills learning_starts
    start = time.perf_counter()
    model.learn(960, reset_num_timesteps=False)
    rollout = time.perf_counter() - start
    env = HumanoidSequenceEnv(render_mode="rgb_array", width=128, height=128)
    env.reset(seed=0)
    env.render()
    render = best_time(lambda: [env.render() for _ in range(96)], 2) * 10
    env.close()
    venv.close()
    return rollout, render


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} threads")
    default = VisualEncoder.load(threads=args.threads)
    fps = {}
    for bf16 in (False, True):
        encoder = VisualEncoder(default.model, bf16=bf16, threads=args.threads)
        fps[bf16] = throughput(encoder, 128, 2048)
        print(f"default encoder (cnn, 64 px input), bf16={bf16}: {fps[bf16]:8.0f} frames/s")
    resnet = VisualEncoder(
        JointPredictor(EncoderSpec(backbone="resnet18", input_size=64, head_width=1024)),
        bf16=True,
        threads=args.threads,
    )
    resnet_fps = throughput(resnet, 128, 512, 2)
    print(
        f"resnet18 at the same 64 px input, bf16:    {resnet_fps:8.0f} frames/s "
        f"(default is {fps[True] / resnet_fps:.1f}x faster)"
    )
    rollout, render = sac_rollout_seconds(args.threads)
    encode = 960 / fps[True]
    total = rollout + render + encode
    print(f"SAC rollout (960 env steps + 120 updates): {rollout:6.2f} s")
    print(
        f"render 960 frames at 128 px:               {render:6.2f} s ({100 * render / total:.0f}%)"
    )
    print(
        f"encode 960 frames:                         {encode:6.2f} s ({100 * encode / total:.1f}%"
        " of a rollout from pixels)"
    )


if __name__ == "__main__":
    main()
