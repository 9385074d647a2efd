#!/usr/bin/env bash
# The learner-budget study (docs/metaworld/budget-study.md): its five sweeps one after the other,
# two runs side by side, each into the records folder its sweep file's header names. Recorded
# runs are skipped, so the same command continues a stopped study.
#   bash scripts/budget-study.sh            # from a worktree of a committed revision
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
bash scripts/ensure-venv.sh
for name in env 0.5 1.0 tot aligned; do
  file="experiments/metaworld-budget-$name.yaml"
  out="$(.venv/bin/python -c 'import sys; from seqreward.experiments.sweep import records_folder; print(records_folder(sys.argv[1]))' "$file")"
  echo "[budget-study] $file -> $out" >&2
  .venv/bin/seqreward sweep "$file" --out "$out" --workers "${WORKERS:-2}"
done
