"""Where a sweep's files go: run directory names (the same for ``train`` and ``sweep``), the
records folder a sweep file names, and the ``sweep.json`` above a run directory."""

from __future__ import annotations

import itertools
import re
from pathlib import Path

from seqreward.registry import get_env


def slug(text: str) -> str:
    """A file-name-safe form of ``text`` (task ids, setting labels)."""
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", text).strip("_.") or "task"


def run_name(env: str, task: str, reward: str, algo: str, seed: int) -> Path:
    """A run's directory below its root, the same for ``train`` and ``sweep``:
    ``<task>/<reward>/<algo>-seed<k>``, or ``.../seed<k>`` for an env whose algorithm is not a
    config field (nav) when the run uses its default algorithm."""
    spec = get_env(env)
    plain = spec.algo_field is None and algo == spec.algos[0]
    return Path(slug(task)) / reward / (f"seed{seed}" if plain else f"{algo}-seed{seed}")


def run_path(out: str | Path, env: str, task: str, reward: str, algo: str, seed: int) -> Path:
    """``out/runs/`` + :func:`run_name`: where a sweep puts a run."""
    return Path(out) / "runs" / run_name(env, task, reward, algo, seed)


def records_folder(sweep_file: str | Path) -> str | None:
    """The folder a sweep file's records go to, where its header names the command that makes
    them (``#   seqreward sweep FILE --out DIR``): that ``DIR``, relative to where the command
    runs; None when the file names no ``--out``."""
    words = Path(sweep_file).read_text().split()
    return next((b for a, b in itertools.pairwise(words) if a == "--out"), None)


def nearest_sweep_file(run: str | Path, root: str | Path) -> Path | None:
    """The ``sweep.json`` nearest above the run directory ``run``, looking no higher than
    ``root``: the sweep that wrote the run, or the sweep whose folder holds it (None: none)."""
    root = Path(root)
    for folder in Path(run).parents:
        if (folder / "sweep.json").is_file():
            return folder / "sweep.json"
        if folder == root:
            break
    return None
