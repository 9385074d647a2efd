#!/usr/bin/env bash
# The whole test suite (lint, format check, tests). Extra arguments go to pytest.
# Two pytest-xdist workers, one per core here (SEQREWARD_TEST_WORKERS=0 runs it serially).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/ensure-venv.sh"
cd "$repo"
"$repo/.venv/bin/ruff" check src tests benchmarks scripts
"$repo/.venv/bin/ruff" format --check src tests benchmarks scripts
exec "$repo/.venv/bin/python" -m pytest -q -n "${SEQREWARD_TEST_WORKERS:-2}" --dist worksteal "$@"
