"""Seconds the diagnosis takes, against the bare reward computation it is built on.

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_diagnosis.py [--frames 100] [--env]

Demo-only mode: a ``--frames``-frame 3-d demo at episode length ``--frames``, every method x
the five default temperatures (target: under 10 s), timed warm (after one call that compiles
the numba kernels), beside the peer: ``sequence_reward`` alone on the same references and
rewards, so the ratio is the diagnosis's own overhead. ``--env``: also
``diagnose metaworld --task button-press`` (MuJoCo reference episodes, 5 seeds; target: under
2 minutes).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from seqreward import diagnose, sequence_reward
from seqreward.diagnosis import demo_references, temperature_grid
from seqreward.distance import demo_cost_scale, euclidean_distance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--env", action="store_true")
    args = parser.parse_args()
    t = np.linspace(0.0, 1.0, args.frames)
    demo = np.stack([np.cos(3 * t), np.sin(3 * t), t], axis=1)
    diagnose(demo, euclidean_distance, episode_length=args.frames)  # compiles
    start = time.perf_counter()
    diagnosis = diagnose(demo, euclidean_distance, episode_length=args.frames)
    seconds = time.perf_counter() - start
    refs = demo_references(demo, args.frames)
    variants = temperature_grid(
        [str(m) for m in dict.fromkeys(s["method"] for s in diagnosis.summary)],
        demo_cost_scale(demo, euclidean_distance),
    )
    start = time.perf_counter()
    for variant in variants:
        for ref in refs:
            sequence_reward(euclidean_distance(ref.frames, demo), variant.method, **variant.options)
    peer = time.perf_counter() - start
    print(
        f"demo-only, {args.frames} frames, {len(variants)} rewards x {len(refs)} references: "
        f"{seconds:.2f} s (target < 10 s); sequence_reward alone {peer:.2f} s; ratio "
        f"{seconds / peer:.2f}"
    )
    if args.env:
        from seqreward.cli import main as cli

        start = time.perf_counter()
        cli(["diagnose", "metaworld", "--task", "button-press", "--no-progress"])
        print(
            f"diagnose metaworld --task button-press: {time.perf_counter() - start:.1f} s "
            "(target < 120 s)"
        )


if __name__ == "__main__":
    main()
