#!/usr/bin/env bash
# A study's sweep files one after the other, two runs side by side, each into the records folder
# its header names (`#   seqreward sweep FILE --out DIR`). Recorded runs are skipped, so the same
# command continues a stopped study; a sweep with a failed run stops the files after it (its
# runs' failed.txt says why). Run it from a worktree of a committed revision:
#   bash scripts/run-sweeps.sh experiments/a.yaml [experiments/b.yaml ...]   # WORKERS=2
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
bash scripts/ensure-venv.sh
for file in "$@"; do
  out="$(.venv/bin/python -c 'import sys; from seqreward.experiments.sweep import records_folder; print(records_folder(sys.argv[1]))' "$file")"
  if [ "$out" = "None" ]; then
    echo "$file: its header names no '--out DIR'; add the sweep command that makes its records" >&2
    exit 2
  fi
  echo "[run-sweeps] $file -> $out" >&2
  .venv/bin/seqreward sweep "$file" --out "$out" --workers "${WORKERS:-2}"
done
