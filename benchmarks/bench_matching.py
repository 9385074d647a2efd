"""Speed of soft-DTW and exact OT against tslearn and POT, measured in the same run.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_matching.py [--repeat N] [--csv PATH]

Prints, for each case, the best-of-N wall time of ours and of the peer, their ratio, and the time
per cost-matrix cell, and writes the same table to ``--csv`` (default docs/bench_matching.csv, the
source of the README's speed table). Soft-DTW times include value and alignment (tslearn:
``compute`` + ``grad``); the batch cases call us once per group of equal-length episodes and
tslearn once per episode.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import ot
from tslearn.metrics import SoftDTW

from seqreward import ot_plan, soft_dtw
from seqreward.io import write_csv

COLUMNS = ["case", "seqreward", "peer", "speed-up", "seqreward ns/cell"]
DEFAULT_CSV = Path(__file__).resolve().parent.parent / "docs" / "bench_matching.csv"


def best_time(fn: Callable[[], object], repeat: int) -> float:
    """Best wall time of ``repeat`` calls of ``fn``, in seconds, after one warm-up call."""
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


def soft_dtw_grouped(costs: list[np.ndarray], gamma: float) -> list[np.ndarray]:
    """Alignments of episodes of mixed lengths: one soft_dtw call per group of equal shapes."""
    groups: dict[tuple[int, ...], list[int]] = {}
    for index, cost in enumerate(costs):
        groups.setdefault(cost.shape, []).append(index)
    alignments: list[np.ndarray] = [np.empty(0)] * len(costs)
    for indices in groups.values():
        _, grouped = soft_dtw(np.stack([costs[i] for i in indices]), gamma)
        for i, alignment in zip(indices, grouped, strict=True):
            alignments[i] = alignment
    return alignments


def format_ms(seconds: float) -> str:
    """Three significant digits (at least one decimal below 100 ms)."""
    ms = seconds * 1e3
    decimals = 3 if ms < 1 else 2 if ms < 10 else 1 if ms < 100 else 0
    return f"{ms:.{decimals}f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--gamma", type=float, default=5.0, help="soft-DTW temperature (paper: 5)")
    parser.add_argument("--csv", type=Path, default=DEFAULT_CSV, help="where to write the table")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    gamma = args.gamma
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, gamma={gamma}")
    header = f"{'case':<34}{'ours':>12}{'peer':>12}{'speed-up':>10}{'ours ns/cell':>14}"
    print(header)
    print("-" * len(header))
    rows = []

    def report(name: str, ours: float, peer_name: str, peer: float, cells: int) -> None:
        print(
            f"{name:<34}{ours * 1e3:>10.3f}ms{peer * 1e3:>10.3f}ms{peer / ours:>9.1f}x"
            f"{ours / cells * 1e9:>14.1f}"
        )
        rows.append(
            {
                "case": name,
                "seqreward": format_ms(ours),
                "peer": f"{peer_name} {format_ms(peer)}",
                "speed-up": f"{peer / ours:.1f}x",
                "seqreward ns/cell": f"{ours / cells * 1e9:.1f}",
            }
        )

    for shape in [(120, 10), (300, 300), (1000, 100), (1000, 1000)]:
        cost = rng.random(shape)
        ours = best_time(lambda c=cost: soft_dtw(c, gamma), args.repeat)
        peer = best_time(lambda c=cost: tslearn_soft_dtw(c, gamma), args.repeat)
        report(f"soft-DTW {shape[0]}x{shape[1]}", ours, "tslearn", peer, cost.size)

    batch = rng.random((1024, 120, 10))
    ours = best_time(lambda: soft_dtw(batch, gamma), args.repeat)
    peer = best_time(lambda: [tslearn_soft_dtw(c, gamma) for c in batch], 1)
    report("soft-DTW batch 1024 x 120x10", ours, "tslearn (loop)", peer, batch.size)

    # 64 learner episodes of 850 to 1000 steps against one 100-frame demonstration
    lengths = np.repeat([1000, 950, 900, 850], 16)
    episodes = [rng.random((length, 100)) for length in rng.permutation(lengths)]
    cells = sum(c.size for c in episodes)
    ours = best_time(lambda: soft_dtw_grouped(episodes, gamma), args.repeat)
    peer = best_time(lambda: [tslearn_soft_dtw(c, gamma) for c in episodes], 1)
    report("soft-DTW batch 64 x (850-1000)x100", ours, "tslearn (loop)", peer, cells)

    for shape in [(120, 10), (1000, 100), (1000, 1000)]:
        cost = rng.random(shape)
        a = np.full(shape[0], 1 / shape[0])
        b = np.full(shape[1], 1 / shape[1])
        repeat = args.repeat if shape[0] * shape[1] <= 1e5 else 1
        ours = best_time(lambda c=cost: ot_plan(c), repeat)
        peer = best_time(lambda c=cost, a=a, b=b: ot.emd(a, b, c), repeat)
        report(f"EMD {shape[0]}x{shape[1]}", ours, "POT", peer, cost.size)

    write_csv(args.csv, rows, COLUMNS)
    print(f"wrote {args.csv}")


if __name__ == "__main__":
    main()
