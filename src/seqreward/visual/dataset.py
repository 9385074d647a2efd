"""A visual-encoder dataset on disk: rendered frames with their privileged pose.

A dataset directory holds compressed shards ``shard-00000.npz`` ... and ``manifest.json``
(the collection's config, ``complete``, and each shard's file name and SHA-256). A shard holds
arrays of one length N: ``images`` (N, H, W, 3) uint8, ``geom_xpos`` (N, 18, 3) geom positions
relative to the torso, ``split`` (N,) indices into :data:`SPLITS`, ``rollout`` (N,) and the
collector's further per-frame columns. An env's collector writes it (the humanoid's:
``seqreward collect humanoid``); :func:`load_dataset` reads it for
:func:`seqreward.visual.train.train_encoder`.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from seqreward.errors import UsageError

SPLITS = ("train", "val", "test", "fallen")


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_dataset(path: str | Path, splits: tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
    """Concatenate a dataset's shards (checking their hashes), optionally only some splits.

    Returns the arrays of :func:`collect_shard`; raises if the manifest is missing or a shard
    does not match it.
    """
    path = Path(path)
    manifest_path = path / "manifest.json"
    if not manifest_path.is_file():
        raise UsageError(
            f"{path} has no manifest.json; create a dataset with "
            f"`seqreward collect humanoid --out {path}`."
        )
    manifest = json.loads(manifest_path.read_text())
    if not manifest.get("complete"):
        raise UsageError(f"{path} is incomplete; rerun the same `seqreward collect` to finish it.")
    wanted = None if splits is None else [SPLITS.index(s) for s in splits]
    parts: dict[str, list[np.ndarray]] = {}
    for shard in manifest["shards"]:
        file = path / shard["file"]
        if sha256_of(file) != shard["sha256"]:
            raise UsageError(f"{file} does not match its manifest hash; recollect that dataset.")
        with np.load(file) as data:
            keep = slice(None) if wanted is None else np.isin(data["split"], wanted)
            for key in data.files:
                parts.setdefault(key, []).append(data[key][keep])
    return {key: np.concatenate(values) for key, values in parts.items()}
