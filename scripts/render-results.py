#!/usr/bin/env python3
"""Regenerate the derived results CSVs and the Markdown results tables (``--check``: compare only).

What is derived from what is declared in docs/tables.yaml; the tables are the
``<!-- results-table: ... -->`` markers of its ``pages`` (README.md and docs/*.md).

.venv/bin/python scripts/render-results.py           # rewrite the CSVs and tables in place
.venv/bin/python scripts/render-results.py --check   # exit 1 if a CSV or a table is stale
.venv/bin/python scripts/render-results.py --check --quick   # the same in about a second,
    # but the CSVs whose builder draws its own bootstrap (budget-by-method) are not recomputed
    # from their records (their pages' tables are still compared with them)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from seqreward.io import write_text

# The table builders are this repository's, beside this script (scripts/results_tables/), not
# part of the installed package; on the path also when this file is loaded by path (the tests).
if str(Path(__file__).resolve().parent) not in sys.path:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
from results_tables import (
    load_tables,
    pages,
    render_tables,
    stale_derived,
    stale_tables,
    write_derived,
)

ROOT = Path(__file__).resolve().parent.parent
TABLES = ROOT / "docs" / "tables.yaml"


def main(argv: list[str] | None = None) -> int:
    """Run the command line; ``argv``: its arguments (default ``sys.argv[1:]``). 1 when stale."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", help="Markdown files (default: the table file's pages)")
    parser.add_argument("--tables", default=TABLES, type=Path, help="the table file (YAML)")
    parser.add_argument(
        "--root", default=ROOT, type=Path, help="the paths' root (default: the repository)"
    )
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 when stale")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="with --check: do not recompute the CSVs whose builder bootstraps (seconds each)",
    )
    args = parser.parse_args(argv)
    if args.quick and not args.check:
        parser.error("--quick only goes with --check")
    spec = load_tables(args.tables)
    root = args.root.resolve()
    files = [root / f for f in args.files] if args.files else pages(spec["pages"], root)
    status = 0
    if args.check:
        for name in stale_derived(spec["tables"], root, quick=args.quick):
            print(f"{name} is stale against its records; run scripts/render-results.py")
            status = 1
    else:
        for name in write_derived(spec["tables"], root):
            print(f"updated {name}")
    for path in files:
        if not path.is_file():
            continue
        name = path.relative_to(root) if path.is_relative_to(root) else path
        text = path.read_text()
        if args.check:
            try:
                stale = stale_tables(text, root)
            except FileNotFoundError as error:
                print(f"{name}: {error}")
                status = 1
                continue
            for csv_path in stale:
                print(f"{name}: the table from {csv_path} is stale; run scripts/render-results.py")
                status = 1
        else:
            rendered = render_tables(text, root)
            if rendered != text:
                write_text(path, rendered)
                print(f"updated {name}")
    return status


if __name__ == "__main__":
    sys.exit(main())
