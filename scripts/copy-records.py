#!/usr/bin/env python3
"""Copy a sweep's small records from another checkout (a sweep worktree) into this one.

    .venv/bin/python scripts/copy-records.py ../sweep-wt/results/humanoid-500k results/humanoid-500k

Copies every ``sweep.json`` and, of each *finished* run (one with ``summary.json``), its
``config.json``, ``summary.json`` and ``metrics.csv``: the files git tracks under ``results/``.
Unfinished runs stay behind (a half-trained record would read as a started run). Prints what
changed; run ``seqreward report`` on the destination afterwards.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

RECORDS = ("config.json", "summary.json", "metrics.csv")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path, help="a sweep folder in another checkout")
    parser.add_argument("destination", type=Path, help="the same sweep's folder here")
    args = parser.parse_args()
    if not args.source.is_dir():
        parser.error(f"{args.source} is not a directory")
    copied = 0
    files = list(args.source.rglob("sweep.json"))
    files += [p.parent / name for p in args.source.rglob("summary.json") for name in RECORDS]
    for path in sorted(files):
        if not path.is_file() or {"checkpoint", "tb"} & set(path.parts):
            continue
        target = args.destination / path.relative_to(args.source)
        if target.is_file() and target.read_bytes() == path.read_bytes():
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, target)
        copied += 1
        print(target)
    print(f"{copied} file(s) copied")
    return 0


if __name__ == "__main__":
    sys.exit(main())
