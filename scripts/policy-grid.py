#!/usr/bin/env python3
"""One GIF of a sweep's final policies: a row per task, a column per method.

    .venv/bin/python scripts/policy-grid.py results/metaworld-cpu docs/metaworld/rollouts.gif \
        --tasks button-press door-close --methods sdtw+ orca --seed 1 \
        --score final_success_steps

Reads each finished run's ``policy.gif``, written when a run finishes and not kept in git: point
it at the checkout where the sweep ran (a sweep worktree), not at copied records. Each tile is
captioned with its method, seed and score; a cell without a run stays grey.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from seqreward.errors import UsageError
from seqreward.experiments.media import policy_grid


def main(argv: list[str] | None = None) -> int:
    """Run the command line; ``argv``: its arguments (default ``sys.argv[1:]``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="a sweep directory (results/<experiment>)")
    parser.add_argument("out", type=Path, help="the GIF to write")
    parser.add_argument("--tasks", nargs="+", default=None, help="rows (default: all, sorted)")
    parser.add_argument("--methods", nargs="+", default=None, help="columns (default: all)")
    parser.add_argument("--seed", type=int, default=None, help="default: each cell's lowest")
    parser.add_argument("--score", default="final_success", help="the score in each caption")
    parser.add_argument("--tile", type=int, default=128, help="tile height in pixels")
    parser.add_argument("--stride", type=int, default=1, help="keep every k-th frame")
    args = parser.parse_args(argv)
    try:
        out = policy_grid(
            args.sweep,
            args.out,
            args.tasks,
            args.methods,
            args.seed,
            args.score,
            tile=args.tile,
            stride=args.stride,
        )
    except UsageError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(f"wrote {out} ({out.stat().st_size / 1e3:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
