#!/usr/bin/env bash
# Create .venv in the repository root and install seqreward into it, once.
# Re-runs are free: the install is redone only when pyproject.toml changes.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
stamp="$venv/.seqreward-installed"
want="$(sha256sum "$repo/pyproject.toml" | cut -d' ' -f1)"
if [ ! -x "$venv/bin/python" ]; then
  echo "[seqreward] creating $venv" >&2
  python3.11 -m venv "$venv" 2>/dev/null || python3 -m venv "$venv"
fi
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[seqreward] installing seqreward and its dependencies into $venv (first run: ~2 minutes)" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    -e "$repo[rl,crossq,metaworld,cluster,dev]"
  # metaworld pins mujoco==3.3.0; without its deps it runs on our MuJoCo 4 (patched at import).
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps metaworld==3.1.1
  echo "$want" > "$stamp"
fi
