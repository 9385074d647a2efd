#!/usr/bin/env bash
# The whole test suite (lint, format check, tests). Extra arguments go to pytest.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/ensure-venv.sh"
cd "$repo"
"$repo/.venv/bin/ruff" check src tests benchmarks
"$repo/.venv/bin/ruff" format --check src tests benchmarks
exec "$repo/.venv/bin/python" -m pytest -q "$@"
