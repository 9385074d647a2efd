#!/usr/bin/env bash
# Bring the learner-budget study's finished runs from the worktree it runs in (default
# ../budget, see docs/RESULTS.md) into this checkout, report each sweep, re-render the tables
# and the curves, and commit the records:
#   bash scripts/budget-sync.sh [WORKTREE]
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
worktree="$(cd "${1:-$repo/../budget}" && pwd)"  # before the cd: a relative path is the caller's
cd "$repo"
bash scripts/sync-records.sh "$worktree" results/metaworld-budget
.venv/bin/python scripts/render-results.py > /dev/null
.venv/bin/python scripts/budget-curves.py
n="$(find results/metaworld-budget -name summary.json | wc -l)"
# the tables that read the study: its own, RESULTS, and the misses it reclassifies
git add results/metaworld-budget docs/metaworld docs/RESULTS.md docs/learner_budgets.csv \
  docs/diagnosis/miss_kinds.csv docs/diagnosis.md
git commit -qm "Meta-World budget study: $n runs recorded" && echo "committed $n runs" || true
