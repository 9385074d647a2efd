#!/usr/bin/env bash
# The learner-budget study (docs/metaworld/budget-study.md): its five sweeps in order.
#   bash scripts/budget-study.sh            # from a worktree of a committed revision
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
exec bash scripts/run-sweeps.sh experiments/metaworld-budget-{env,0.5,1.0,tot,aligned}.yaml
