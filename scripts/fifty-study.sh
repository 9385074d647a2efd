#!/usr/bin/env bash
# Issue 45's prospective test (docs/diagnosis.md): the eight tasks' rewards, then --reward auto.
#   bash scripts/fifty-study.sh             # from a worktree of a committed revision
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exec bash scripts/run-sweeps.sh experiments/metaworld-fifty.yaml experiments/metaworld-fifty-auto.yaml
