#!/usr/bin/env bash
# Copy a study's finished runs from the worktree it runs in into this checkout and report every
# sweep folder under it that holds a finished run (what scripts/budget-sync.sh and
# scripts/fifty-sync.sh share):
#   bash scripts/sync-records.sh WORKTREE results/<study>
set -euo pipefail
worktree="$(cd "$1" && pwd)"  # before the cd below: a relative WORKTREE is the caller's
folder="$2"
cd "$(dirname "${BASH_SOURCE[0]}")/.."
.venv/bin/python scripts/copy-records.py "$worktree/$folder" "$folder" | tail -1
[ -d "$folder" ] || exit 0
find "$folder" -name sweep.json -not -path "*/runs/*" | sort | while IFS= read -r sweep; do
  dir="$(dirname "$sweep")"
  if [ -n "$(find "$dir" -name summary.json -print -quit)" ]; then
    .venv/bin/seqreward report "$dir" > /dev/null < /dev/null
  else
    echo "[sync-records] $dir: no finished run yet, not reported" >&2
  fi
done
