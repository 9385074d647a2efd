#!/usr/bin/env bash
# Copy a study's finished runs from the worktree it runs in into this checkout and report every
# sweep folder under it (what scripts/budget-sync.sh and scripts/fifty-sync.sh share):
#   bash scripts/sync-records.sh WORKTREE results/<study>
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
worktree="$(cd "$1" && pwd)"
folder="$2"
cd "$repo"
.venv/bin/python scripts/copy-records.py "$worktree/$folder" "$folder" | tail -1
find "$folder" -name sweep.json -not -path "*/runs/*" | sort | while read -r sweep; do
  .venv/bin/seqreward report "$(dirname "$sweep")" > /dev/null
done
