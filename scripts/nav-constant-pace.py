#!/usr/bin/env python3
"""Every learner setup we tried on the constant-pace demo with SDTW+, trained where missing.

    .venv/bin/python scripts/nav-constant-pace.py        # train what is missing, write the CSV

Runs go to results/nav-constant-pace/<attempt>/seed<k>/ (small records tracked by git); the
table goes to docs/nav/constant_pace_attempts.csv, which the README renders. A recorded run
whose config differs from the attempt's is trained again.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

from seqreward.envs.nav.run import NavConfig, NavRun, load_metrics, load_summary
from seqreward.io import write_csv

ROOT = Path(__file__).resolve().parent.parent
RUNS = ROOT / "results" / "nav-constant-pace"
TABLE = ROOT / "docs" / "nav" / "constant_pace_attempts.csv"

# (name, what it tries, NavConfig overrides, seeds); SDTW+ on constant pace, one-hot observation
ATTEMPTS: list[tuple[str, str, dict, list[int]]] = [
    ("ppo-defaults", "PPO, the paper's Table 1 (ent_coef 0.25)", {}, [9, 1]),
    (
        "ppo-ent0.05-32envs",
        "PPO, ent_coef 0.05, 32 envs, no advantage normalisation",
        {"steps": 300_000, "ent_coef": 0.05, "n_envs": 32, "normalize_advantage": False},
        [9],
    ),
    (
        "ppo-ent0.05-mc-lr1e-3",
        "PPO, ent_coef 0.05, Monte-Carlo advantages (GAE lambda 1), lr 1e-3, 32 envs",
        {
            "steps": 300_000,
            "ent_coef": 0.05,
            "gae_lambda": 1.0,
            "n_envs": 32,
            "learning_rate": 1e-3,
        },
        [9],
    ),
    (
        "ppo-ent0.1-then-0.02",
        "PPO, ent_coef 0.1 then 0.02 from 60% of training, no advantage normalisation",
        {
            "steps": 300_000,
            "ent_coef_schedule": [[0, 0.1], [0.6, 0.02]],
            "normalize_advantage": False,
        },
        [9],
    ),
    (
        "ppo-ent0.1-then-0.02-32envs",
        "the same with 32 envs",
        {
            "steps": 300_000,
            "ent_coef_schedule": [[0, 0.1], [0.6, 0.02]],
            "normalize_advantage": False,
            "n_envs": 32,
        },
        [9],
    ),
    (
        "ppo-ent0.1-then-0.02-32envs-norm",
        "the same with advantage normalisation",
        {"steps": 300_000, "ent_coef_schedule": [[0, 0.1], [0.6, 0.02]], "n_envs": 32},
        [9],
    ),
    (
        "ppo-10-steps-ent0.05",
        "PPO, 10-step episodes (the release's default), ent_coef 0.05",
        {"steps": 200_000, "episode_length": 10, "ent_coef": 0.05},
        [9],
    ),
    (
        "ppo-10-steps-ent0.1",
        "PPO, 10-step episodes, ent_coef 0.1",
        {"steps": 200_000, "episode_length": 10, "ent_coef": 0.1},
        [9],
    ),
    (
        "dqn",
        "DQN (SequenceReplayBuffer), epsilon 1 -> 0.02 over half of training",
        {"algo": "dqn", "steps": 300_000, "learning_rate": 1e-3},
        [9],
    ),
    (
        "dqn-long-exploration",
        "DQN, epsilon 1 -> 0.1 over 90% of training",
        {
            "algo": "dqn",
            "steps": 300_000,
            "learning_rate": 1e-3,
            "dqn_exploration_fraction": 0.9,
            "dqn_final_eps": 0.1,
        },
        [9],
    ),
]


def attempt_config(overrides: dict, seed: int) -> NavConfig:
    return NavConfig(demo="constant-pace", reward="sdtw+", seed=seed, **overrides)


def set_value(key: str, value: object) -> str:
    """``KEY=VALUE`` as ``seqreward train nav --set`` reads it (quoted when the shell needs)."""
    text = value if isinstance(value, str) else json.dumps(value).replace(" ", "")
    return f"'{key}={text}'" if "[" in text else f"{key}={text}"


def recorded_config(run: Path) -> dict | None:
    path = run / "config.json"
    return json.loads(path.read_text())["config"] if path.is_file() else None


def main() -> int:
    rows = []
    for name, what, overrides, seeds in ATTEMPTS:
        finals, bests, path = [], [], ""
        for seed in seeds:
            config = attempt_config(overrides, seed)
            run = RUNS / name / f"seed{seed}"
            wanted = json.loads(json.dumps(dataclasses.asdict(config)))
            recorded = recorded_config(run)
            defaults = json.loads(json.dumps(dataclasses.asdict(NavConfig())))
            same = recorded is not None and all(  # fields added since a run count as defaults
                recorded.get(k, defaults[k]) == v for k, v in wanted.items()
            )
            if load_summary(run) is None or not same:
                print(f"training {name} seed {seed}", flush=True)
                NavRun(config, run, progress=sys.stderr.isatty()).run()
            summary = load_summary(run)
            finals.append(summary["final_success"])
            bests.append(max(r["success"] for r in load_metrics(run)))
            path = path or summary["final_cells"]
        flags = " ".join(f"--set {set_value(k, v)}" for k, v in overrides.items())
        rows.append(
            {
                "attempt": what,
                "steps": f"{attempt_config(overrides, 9).steps // 1000}k",
                "seeds": " ".join(map(str, seeds)),
                "final success": " / ".join(f"{v:.2f}" for v in finals),
                "best during training": " / ".join(f"{v:.2f}" for v in bests),
                "final path (first seed)": path,
                "command": f"seqreward train nav --demo constant-pace {flags}".strip(),
            }
        )
    write_csv(TABLE, rows, list(rows[0]))
    print(f"wrote {TABLE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
