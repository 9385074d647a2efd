"""Visual-encoder speed on this machine: encoder frames/s (fp32 vs bf16, against a ResNet-18 of
the same input in the same run), and the share of rendering plus encoding in one SAC rollout
trained from pixels, for the shipped encoder's frames and the first (128 px, reflective) path.

    .venv/bin/python benchmarks/bench_visual.py [--threads 2] [--encoder front+top]
        [--csv docs/bench_visual.csv]

``--csv`` also writes the measurements as a table (``what``, ``value``) that the README renders.

A SAC rollout here is what ``seqreward train humanoid`` does per rollout: 8 envs x 120 steps,
120 gradient steps; from pixels it also renders 960 frames (as the encoder's ``RenderSpec``
says) and encodes them at episode end. The last line is the env steps/s of a pixel run alone:
8 envs stepping with random actions, every frame rendered and encoded, no learning.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from bench_matching import best_time  # the benchmarks' one timing helper
from seqreward.visual.encoder import EncoderSpec, JointPredictor, VisualEncoder
from seqreward.visual.rendering import RenderSpec
from seqreward.visual.train import throughput

LEGACY = RenderSpec(128, 1.0, "reflective", ("front",))  # the first shipped encoder's frames


def sac_rollout_seconds(threads: int) -> float:
    """Seconds of 960 env steps + 120 SAC updates (state observations, no rendering)."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import DummyVecEnv

    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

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
    venv.close()
    return rollout


def render_seconds(render: RenderSpec) -> float:
    """Seconds to render 960 frames as ``render`` says (the physics step not included)."""
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    env = HumanoidSequenceEnv(render_mode="rgb_array", **render.env_kwargs())
    env.reset(seed=0)
    env.render()
    seconds = best_time(lambda: [env.render() for _ in range(96)], 3) * 10
    env.close()
    return seconds


def pixel_steps_per_second(encoder: VisualEncoder, episodes: int = 1) -> float:
    """Env steps/s of 8 envs stepping, rendering every frame and encoding each episode."""
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    envs = [
        HumanoidSequenceEnv(
            render_mode="rgb_array", frame_in_info=True, **encoder.spec.render_spec().env_kwargs()
        )
        for _ in range(8)
    ]
    rng = np.random.default_rng(0)
    for k, env in enumerate(envs):
        env.reset(seed=k)
        env.render()  # the renderer is made once, before timing
    start = time.perf_counter()
    for _ in range(episodes):
        frames = []
        for _ in range(120):
            for env in envs:
                action = rng.uniform(-0.4, 0.4, env.action_space.shape)
                frames.append(env.step(action)[4]["frame"])
        encoder.encode(np.stack(frames))
    seconds = time.perf_counter() - start
    for env in envs:
        env.close()
    return episodes * 960 / seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--csv", default=None, help="also write the table to this CSV file")
    parser.add_argument(
        "--encoder", default=None, help="model directory or shipped encoder (default: front+top)"
    )
    args = parser.parse_args()
    table: list[dict[str, str]] = []
    torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {args.threads} threads")
    default = VisualEncoder.load(args.encoder, threads=args.threads)
    render = default.spec.render_spec()
    frames = f"{render.size} px, cameras {'+'.join(render.cameras)}"
    fps = {}
    for bf16 in (False, True):
        encoder = VisualEncoder(default.model, bf16=bf16, threads=args.threads)
        fps[bf16] = throughput(encoder, render.size, 2048)
        print(
            f"encoder ({default.spec.backbone}, {frames}), bf16={bf16}: {fps[bf16]:8.0f} frames/s"
        )
    resnet = VisualEncoder(
        JointPredictor(EncoderSpec(backbone="resnet18", input_size=64, head_width=1024)),
        bf16=True,
        threads=args.threads,
    )
    resnet_fps = throughput(resnet, 64, 512, 2)
    print(
        f"resnet18 at a 64 px input, bf16:             {resnet_fps:8.0f} frames/s "
        f"(default is {fps[True] / resnet_fps:.1f}x faster)"
    )
    rollout = sac_rollout_seconds(args.threads)
    encode = 960 / fps[True]
    print(f"SAC rollout (960 env steps + 120 updates): {rollout:6.2f} s")
    seconds = render_seconds(render)
    share = 100 * (seconds + encode) / (rollout + seconds + encode)
    print(
        f"encoder's frames ({frames}, view {render.view}, {render.scene}): "
        f"render 960 in {seconds:5.2f} s, encode {encode:4.2f} s: render + encode {share:.0f}% "
        "of a rollout from pixels"
    )
    if render != LEGACY:
        legacy = render_seconds(LEGACY)
        print(
            f"first encoder's frames (128 px, view 1.0, reflective): render 960 in {legacy:5.2f}"
            f" s ({100 * legacy / (rollout + legacy):.0f}% of a rollout, encoding aside)"
        )
    steps = pixel_steps_per_second(VisualEncoder(default.model, threads=args.threads))
    print(f"pixel run alone (8 envs, render + encode, no learning): {steps:6.0f} env steps/s")
    table += [
        {
            "what": f"encoder ({frames}), fp32 / bf16, {args.threads} thread(s)",
            "value": f"{fps[False]:,.0f} / {fps[True]:,.0f} frames/s",
        },
        {
            "what": "ResNet-18 at a 64 px input, bf16",
            "value": f"{resnet_fps:,.0f} frames/s (the default is {fps[True] / resnet_fps:.1f}x "
            "faster)",
        },
        {"what": "one SAC rollout: 960 env steps + 120 updates", "value": f"{rollout:.2f} s"},
        {
            "what": f"rendering its 960 frames ({frames}, view {render.view}, {render.scene})",
            "value": f"{seconds:.2f} s",
        },
        {"what": "encoding its 960 frames (bf16)", "value": f"{encode:.2f} s"},
        {"what": "render + encode, share of a rollout from pixels", "value": f"{share:.0f}%"},
        {"what": "pixel run alone (8 envs, render + encode)", "value": f"{steps:,.0f} env steps/s"},
    ]
    if render != LEGACY:
        table.insert(
            4,
            {
                "what": "rendering them as the first encoder read them (128 px, reflective)",
                "value": f"{legacy:.2f} s",
            },
        )
    if args.csv:
        from seqreward.io import write_csv

        write_csv(args.csv, table, ["what", "value"])
        print(f"wrote {args.csv}")


if __name__ == "__main__":
    main()
