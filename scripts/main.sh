#!/usr/bin/env bash
# The main job on the embedded default. Extra arguments go to `seqreward main`.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$repo/scripts/ensure-venv.sh"
cd "$repo"
exec "$repo/.venv/bin/seqreward" main "$@"
