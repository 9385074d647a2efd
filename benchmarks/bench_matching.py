"""Speed of soft-DTW and exact OT against tslearn and POT, measured in the same run.

    .venv/bin/python benchmarks/bench_matching.py [--repeat N]

Prints, for each case, the best-of-N wall time of ours and of the peer, their ratio, and the time
per cost-matrix cell. Soft-DTW times include value and alignment (tslearn: ``compute`` +
``grad``); the batch case calls us once on (B, T, M) and tslearn once per episode.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
import ot
from tslearn.metrics import SoftDTW

from seqreward import ot_plan, soft_dtw


def best_time(fn, repeat: int) -> float:
    fn()  # warm-up (JIT compilation, caches)
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def tslearn_soft_dtw(cost: np.ndarray, gamma: float) -> None:
    sdtw = SoftDTW(cost, gamma=gamma)
    sdtw.compute()
    sdtw.grad()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--gamma", type=float, default=5.0, help="soft-DTW temperature (paper: 5)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    gamma = args.gamma
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, gamma={gamma}")
    header = f"{'case':<28}{'ours':>12}{'peer':>12}{'speed-up':>10}{'ours ns/cell':>14}"
    print(header)
    print("-" * len(header))

    def report(name: str, ours: float, peer: float, cells: int) -> None:
        print(
            f"{name:<28}{ours * 1e3:>10.3f}ms{peer * 1e3:>10.3f}ms{peer / ours:>9.1f}x"
            f"{ours / cells * 1e9:>14.1f}"
        )

    for shape in [(120, 10), (1000, 100), (1000, 1000)]:
        cost = rng.random(shape)
        repeat = args.repeat if shape[0] * shape[1] <= 1e5 else max(1, args.repeat // 2)
        ours = best_time(lambda c=cost: soft_dtw(c, gamma), repeat)
        peer = best_time(lambda c=cost: tslearn_soft_dtw(c, gamma), repeat)
        report(f"soft-DTW {shape[0]}x{shape[1]}", ours, peer, cost.size)

    batch = rng.random((1024, 120, 10))
    ours = best_time(lambda: soft_dtw(batch, gamma), args.repeat)
    peer = best_time(lambda: [tslearn_soft_dtw(c, gamma) for c in batch], 1)
    report("soft-DTW batch 1024x120x10", ours, peer, batch.size)

    for shape in [(120, 10), (1000, 100), (1000, 1000)]:
        cost = rng.random(shape)
        a = np.full(shape[0], 1 / shape[0])
        b = np.full(shape[1], 1 / shape[1])
        repeat = args.repeat if shape[0] * shape[1] <= 1e5 else 1
        ours = best_time(lambda c=cost: ot_plan(c), repeat)
        peer = best_time(lambda c=cost, a=a, b=b: ot.emd(a, b, c), repeat)
        report(f"EMD {shape[0]}x{shape[1]}", ours, peer, cost.size)


if __name__ == "__main__":
    main()
