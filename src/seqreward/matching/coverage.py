"""Ordered coverage (ORCA, Hung et al., ICML 2025).

``covered[t, j]`` is the best probability that the learner, by step t, has matched demonstration
frames 0..j in order, where matching frame j at step t has probability ``similarity[t, j]``::

    covered[t, j] = max(covered[t-1, j], covered[t, j-1] * similarity[t, j])

with ``covered[-1, j] = 0`` and ``covered[t, -1] = 1``. ``covered[t, M-1]`` is ORCA's reward.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["ordered_coverage"]


@numba.njit(cache=True, nogil=True, parallel=True)
def _batch_ordered_coverage(similarity, covered):  # pragma: no cover
    n_batch, n_rows, n_cols = similarity.shape
    for b in numba.prange(n_batch):
        for t in range(n_rows):
            previous_frame = 1.0  # covered[t, -1]: the empty prefix is always covered
            for j in range(n_cols):
                earlier = covered[b, t - 1, j] if t > 0 else 0.0
                value = max(earlier, previous_frame * similarity[b, t, j])
                covered[b, t, j] = value
                previous_frame = value


def ordered_coverage(similarity: np.ndarray) -> np.ndarray:
    """Ordered coverage table of a batch of similarity matrices.

    Args:
        similarity: (B, T, M) float64 array, entries in [0, 1] (e.g. ``exp(-cost / tau)``).

    Returns:
        (B, T, M) float64 array ``covered``; non-decreasing along t.
    """
    similarity = np.ascontiguousarray(similarity, dtype=np.float64)
    covered = np.empty_like(similarity)
    _batch_ordered_coverage(similarity, covered)
    return covered
