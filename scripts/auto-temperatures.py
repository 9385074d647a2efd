"""What ``gamma="auto"``, ``tau="auto"`` and ``eps="auto"`` resolve to on the shipped envs'
demos, beside the temperatures their runs trained with.

Writes ``docs/diagnosis/auto_temperatures.csv`` (``--check``: compare instead):

    python scripts/auto-temperatures.py [--check]
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
OUT = REPO / "docs" / "diagnosis" / "auto_temperatures.csv"


def rows() -> list[dict]:
    from seqreward.distance import demo_cost_scale
    from seqreward.envs.humanoid import run as humanoid
    from seqreward.envs.metaworld import run as metaworld
    from seqreward.envs.metaworld.env import ORCA_TASKS as TASKS  # the comparison's ten
    from seqreward.envs.nav import run as nav
    from seqreward.rewards.methods import AUTO_FACTORS

    found = []

    def add(env, task, demo, reward, trained):
        scale = demo_cost_scale(reward.demo, reward.distance)
        found.append(
            {
                "env": env,
                "task": task,
                "demo": demo,
                "demo_frames": len(reward.demo),
                "cost_scale": f"{scale:.4g}",
                **{f"auto_{k}": f"{f * scale:.3g}" for k, f in AUTO_FACTORS.items()},
                "trained_with": trained,
            }
        )

    for demo in ("constant-pace", "variable-pace"):
        config = nav.NavConfig(demo=demo, reward="sdtw+")
        add("nav", demo, demo, nav.sequence_reward_fn(config), "gamma 5 (the paper)")
    for task in ("left-arm-up", "both-arms-out"):
        config = humanoid.HumanoidConfig(task=task, reward="sdtw+", distance="state")
        add("humanoid", task, "shipped", humanoid.sequence_reward_fn(config), "gamma 5, tau 1")
    tuned = "gamma 0.1 (SDTW+), tau 0.1, eps 0.01 (TemporalOT), ORCA tau 0.3"
    aligned = "as misaligned; SDTW+ learns at gamma 0.1, ORCA at tau 3, not at 0.3"
    for task in TASKS:
        settings = [("medium", tuned)]
        if task in ("button-press", "door-close"):  # the tasks trained on aligned demos
            settings.append(("none", aligned))
        for misalign, trained in settings:
            config = metaworld.MetaWorldConfig(task=task, reward="sdtw+", misalign=misalign)
            reward = metaworld.sequence_reward_fn(config, metaworld.demonstration(config))
            add("metaworld", task, misalign, reward, trained)
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    table = rows()
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(table[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(table)
    if args.check:
        same = OUT.is_file() and OUT.read_text() == buffer.getvalue()
        print("up to date" if same else f"stale: {OUT.relative_to(REPO)}")
        return 0 if same else 1
    from seqreward.io import write_text

    write_text(OUT, buffer.getvalue())
    print(buffer.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
