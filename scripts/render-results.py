#!/usr/bin/env python3
"""Regenerate the README's results tables from the CSVs under docs/ (``--check``: only compare).

.venv/bin/python scripts/render-results.py           # rewrite README.md in place
.venv/bin/python scripts/render-results.py --check   # exit 1 if a table is stale
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from seqreward.experiments.results_tables import (
    DERIVED,
    csv_text,
    render_tables,
    stale_derived,
    stale_tables,
)
from seqreward.io import write_text

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "files", nargs="*", default=["README.md", "docs/RESULTS.md"], help="Markdown files"
    )
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 when stale")
    args = parser.parse_args()
    status = 0
    if args.check:
        for name in stale_derived(ROOT):
            print(f"{name} is stale against its records; run scripts/render-results.py")
            status = 1
    else:
        for name, build in DERIVED.items():
            rows = build(ROOT)
            if rows:
                write_text(ROOT / name, csv_text(rows))
    for name in args.files:
        if not (ROOT / name).is_file():
            continue
        path = ROOT / name
        text = path.read_text()
        if args.check:
            for csv_path in stale_tables(text, ROOT):
                print(f"{name}: the table from {csv_path} is stale; run scripts/render-results.py")
                status = 1
        else:
            rendered = render_tables(text, ROOT)
            if rendered != text:
                write_text(path, rendered)
                print(f"updated {name}")
    return status


if __name__ == "__main__":
    sys.exit(main())
