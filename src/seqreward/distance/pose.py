"""Distances between humanoid poses given as torso-relative geom positions (18, 3)."""

from __future__ import annotations

import numpy as np

TORSO_GEOM = 1
ARM_GEOMS = slice(12, 18)  # right upper arm, lower arm, hand; left upper arm, lower arm, hand
ALL_GEOMS = slice(None)


def pose_distance(learner: np.ndarray, demo: np.ndarray, geoms: slice = ARM_GEOMS) -> np.ndarray:
    """Frobenius distance between geom sets.

    Args:
        learner: (..., T, G, 3) geom positions.
        demo: (M, G, 3) geom positions.
        geoms: which geoms count (arms by default; ``ALL_GEOMS`` for all).

    Returns:
        (..., T, M) costs ``||learner[t, geoms] - demo[j, geoms]||_F``.
    """
    a = np.asarray(learner, dtype=np.float64)[..., :, None, geoms, :]
    b = np.asarray(demo, dtype=np.float64)[:, geoms, :]
    return np.sqrt(np.square(a - b).sum(axis=(-1, -2)))
