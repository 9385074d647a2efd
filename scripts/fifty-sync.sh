#!/usr/bin/env bash
# Bring the prospective test's finished runs from the worktree it runs in (default ../fifty)
# into this checkout, score the committed predictions against them, re-render, and commit:
#   bash scripts/fifty-sync.sh [WORKTREE]
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
worktree="$(cd "${1:-$repo/../fifty}" && pwd)"  # before the cd: a relative path is the caller's
cd "$repo"
bash scripts/sync-records.sh "$worktree" results/metaworld-fifty
.venv/bin/python scripts/predict-fifty.py score > /dev/null
.venv/bin/python scripts/render-results.py > /dev/null
n="$(find results/metaworld-fifty -name summary.json | wc -l)"
git add results/metaworld-fifty docs/diagnosis/prospective-fifty.csv \
  docs/diagnosis/prospective-fifty-summary.csv docs/diagnosis/ceiling-fifty.csv docs/diagnosis.md
git commit -qm "Meta-World prospective test: $n runs recorded" && echo "committed $n runs" || true
