#!/usr/bin/env python3
"""Episode lengths of Meta-World's fifty MT1 tasks, from their scripted policies.

    .venv/bin/python scripts/metaworld-episode-lengths.py   # writes the package's table

ORCA's ten tasks keep the release's simulator steps (125; lever-pull and basketball 175). For
every other task the episode is the scripted policy's latest first success over the placement
seeds 0-4 it succeeds on (simulator steps, under the running MuJoCo with seqreward's patch,
actions clipped to [-1, 1], at most Meta-World's 500), times 1.5, rounded up to a multiple of 25
and at least 125: ORCA's own lengths are 1.05 (door-lock) to 1.97 (lever-pull) times its
policies' latest first successes here, and 1.5 lies in the middle of them. A task whose policy
fails at the demo's placement (seed 0) or on more than two of the five gets no length and is
named with the seeds it fails on: its demonstration, or its expert reference episodes, would not
do the task. Writes ``src/seqreward/envs/metaworld/data/metaworld_tasks.csv`` (task,
simulator steps, camera, first successes, source) atomically, with a progress bar.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from tqdm import tqdm

from seqreward.envs.metaworld import env as mw
from seqreward.io import write_csv

OUT = Path(__file__).resolve().parents[1] / "src/seqreward/envs/metaworld/data/metaworld_tasks.csv"
LIMIT = 500  # Meta-World's max_path_length
SEEDS = range(5)
MIN_SUCCESSES = 3  # of the five placements; and the demo's (seed 0) among them


def first_success(task: str, seed: int) -> int | None:
    """The simulator step (1-based) of the scripted policy's first success, or None."""
    env = mw.make_task_env(task, seed, checked=False)
    env.seed(seed)
    state, _ = env.reset()
    policy = mw.scripted_policy(task, checked=False)
    try:
        for step in range(1, LIMIT + 1):
            state, _, _, _, info = env.step(np.clip(policy.get_action(state), -1.0, 1.0))
            if info["success"]:
                return step
        return None
    finally:
        env.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    envs, _ = mw._import_metaworld()
    tasks = sorted(name.removesuffix("-v3-goal-observable") for name in envs)
    rows = []
    for task in tqdm(tasks, desc="scripted policies", unit="task"):
        firsts = [first_success(task, seed) for seed in SEEDS]
        shown = " ".join("-" if f is None else str(f) for f in firsts)
        if task in mw.ORCA_TASKS:
            steps, camera = mw.ORCA_TASKS[task]
            source = "ORCA's release"
        elif firsts[0] is None or sum(f is not None for f in firsts) < MIN_SUCCESSES:
            failed = ", ".join(str(s) for s, f in zip(SEEDS, firsts, strict=True) if f is None)
            steps, camera = "", "corner"
            source = (
                f"its scripted policy does not succeed within {LIMIT} steps at seed(s) {failed}"
            )
        else:
            latest = max(f for f in firsts if f is not None)
            steps = max(125, 25 * math.ceil(1.5 * latest / 25))
            camera, source = "corner", "1.5 x the latest first success, a multiple of 25"
        rows.append(
            {
                "task": task,
                "sim_steps": steps,
                "camera": camera,
                "first_success_seeds_0_4": shown,
                "source": source,
            }
        )
    write_csv(args.out, rows, list(rows[0]))
    print(f"wrote {args.out} ({sum(r['sim_steps'] != '' for r in rows)} of {len(rows)} tasks)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
