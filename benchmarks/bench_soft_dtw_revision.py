"""Soft-DTW kernel of this checkout against the one of an earlier git revision, same process.

    .venv/bin/python benchmarks/bench_soft_dtw_revision.py [--rev 8561368]

Both kernels time the same costs in interleaved repeats (the minimum of each is reported), so a
busy machine slows both alike; this is how a kernel change shows it leaves a case unchanged.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from seqreward.matching import time_warping as current

ROOT = Path(__file__).resolve().parent.parent
CASES = {"120x10": (1, 120, 10), "batch 1024 x 120x10": (1024, 120, 10), "1000x100": (1, 1000, 100)}


def load_revision(rev: str):
    """The ``time_warping`` module as it was at ``rev`` (imported under another name)."""
    source = subprocess.run(
        ["git", "show", f"{rev}:src/seqreward/matching/time_warping.py"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.replace("cache=True", "cache=False")
    path = Path(tempfile.mkdtemp()) / "time_warping_at_rev.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("time_warping_at_rev", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def seconds_per_call(module, cost: np.ndarray, budget: float = 0.2) -> float:
    start, calls = time.perf_counter(), 0
    while time.perf_counter() - start < budget:
        module.soft_dtw(cost, 5.0)
        calls += 1
    return (time.perf_counter() - start) / calls


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="8561368", help="git revision to compare against")
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    old = load_revision(args.rev)
    rng = np.random.default_rng(0)
    print(f"{'case':<22}{'at ' + args.rev:>14}{'now':>12}{'now / then':>12}")
    for name, shape in CASES.items():
        cost = rng.random(shape)
        cost = cost[0] if shape[0] == 1 else cost
        for module in (old, current):
            module.soft_dtw(cost, 5.0)  # compile
        times: dict[str, list[float]] = {"old": [], "new": []}
        for _ in range(args.repeats):
            times["old"].append(seconds_per_call(old, cost))
            times["new"].append(seconds_per_call(current, cost))
        then, now = min(times["old"]), min(times["new"])
        print(f"{name:<22}{then * 1e3:>11.3f} ms{now * 1e3:>9.3f} ms{now / then:>12.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
