"""Euclidean distances between state vectors (joint angles, positions, any flat observation).

Both functions compare every learner frame with every demonstration frame, batched like the
other distances: learner (..., T, D), demo (M, D) -> cost (..., T, M), in float64. The
differences are taken exactly (no ``|x|^2 + |y|^2 - 2 x.y`` expansion, which loses the small
distances to cancellation), a bounded number of rows at a time so that memory stays small.
"""

from __future__ import annotations

import numpy as np

__all__ = ["euclidean_distance", "squared_euclidean_distance"]

_CHUNK_ELEMENTS = 1 << 22  # differences held at once: 32 MiB of float64


def _as_vectors(array: object, name: str, function: str) -> np.ndarray:
    vectors = np.asarray(array)
    if vectors.dtype == object or not (
        np.issubdtype(vectors.dtype, np.number) or vectors.dtype == np.bool_
    ):
        raise ValueError(
            f"{function}: {name} must be a real-valued array, got dtype {vectors.dtype}."
        )
    if np.iscomplexobj(vectors):
        raise ValueError(f"{function}: {name} must be real-valued, got dtype {vectors.dtype}.")
    return vectors.astype(np.float64, copy=False)


def _check(learner: object, demo: object, function: str) -> tuple[np.ndarray, np.ndarray]:
    x = _as_vectors(learner, "learner", function)
    y = _as_vectors(demo, "demo", function)
    if x.ndim < 2:
        raise ValueError(
            f"{function}: learner must have shape (T, D) or (..., T, D) (T frames of D-dim "
            f"state vectors), got shape {x.shape}; a single frame is learner[None]."
        )
    if y.ndim != 2:
        raise ValueError(
            f"{function}: demo must have shape (M, D) (M frames of D-dim state vectors), got "
            f"shape {y.shape}."
        )
    if x.shape[-1] != y.shape[-1]:
        raise ValueError(
            f"{function}: learner and demo must have the same state dimension D, got learner "
            f"{x.shape} (D={x.shape[-1]}) and demo {y.shape} (D={y.shape[-1]})."
        )
    return x, y


def squared_euclidean_distance(learner: np.ndarray, demo: np.ndarray) -> np.ndarray:
    """Squared Euclidean distance between state vectors.

    Args:
        learner: (T, D) or batched (..., T, D), e.g. (B, T, D), learner state vectors.
        demo: (M, D) demonstration state vectors.

    Returns:
        (..., T, M) float64 costs ``sum_d (learner[..., t, d] - demo[j, d])^2``.
    """
    x, y = _check(learner, demo, "squared_euclidean_distance")
    n_demo, dim = y.shape
    rows = x.reshape(-1, dim)
    cost = np.empty((len(rows), n_demo))
    step = max(1, _CHUNK_ELEMENTS // max(1, n_demo * dim))
    for start in range(0, len(rows), step):
        diff = rows[start : start + step, None, :] - y[None, :, :]
        np.einsum("tmd,tmd->tm", diff, diff, out=cost[start : start + step])
    return cost.reshape(*x.shape[:-1], n_demo)


def euclidean_distance(learner: np.ndarray, demo: np.ndarray) -> np.ndarray:
    """Euclidean distance between state vectors.

    Args:
        learner: (T, D) or batched (..., T, D), e.g. (B, T, D), learner state vectors.
        demo: (M, D) demonstration state vectors.

    Returns:
        (..., T, M) float64 costs ``||learner[..., t] - demo[j]||_2``.
    """
    x, y = _check(learner, demo, "euclidean_distance")
    return np.sqrt(squared_euclidean_distance(x, y))
