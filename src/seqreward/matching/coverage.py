"""Ordered coverage (ORCA: Huey et al., ICML 2025, "Imitation Learning from a Single Temporally
Misaligned Video").

``covered[t, j]`` is the best probability that the learner, by step t, has matched demonstration
frames 0..j in order, where matching frame j at step t has probability ``similarity[t, j]``::

    covered[t, j] = max(covered[t-1, j], covered[t, j-1] * similarity[t, j])    (j < M-1)
    covered[t, M-1] = covered[t, M-2] * similarity[t, M-1]                      (the release)

with ``covered[-1, j] = 0`` and ``covered[t, -1] = 1``. ``covered[t, M-1]`` is ORCA's reward. The
authors' release takes no running maximum in the last column, so the reward falls when the learner
leaves the final demonstration frame; ``monotone=True`` takes it there too (the reward then never
decreases). With M = 1 the reward is ``similarity[t, 0]`` (``monotone``: its running maximum).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["ordered_coverage"]


@numba.njit(cache=True, nogil=True, parallel=True)
def _batch_ordered_coverage(similarity, monotone, covered):  # pragma: no cover
    n_batch, n_rows, n_cols = similarity.shape
    for b in numba.prange(n_batch):
        for t in range(n_rows):
            previous_frame = 1.0  # covered[t, -1]: the empty prefix is always covered
            for j in range(n_cols):
                reached = previous_frame * similarity[b, t, j]
                if j < n_cols - 1 or monotone:
                    earlier = covered[b, t - 1, j] if t > 0 else 0.0
                    reached = max(earlier, reached)
                covered[b, t, j] = reached
                previous_frame = reached


def ordered_coverage(similarity: np.ndarray, monotone: bool = False) -> np.ndarray:
    """Ordered coverage table of a batch of similarity matrices.

    Args:
        similarity: (B, T, M) float64 array, entries in [0, 1] (e.g. ``exp(-cost / tau)``).
        monotone: take the running maximum over t in the last column as well (default False:
            the release's table).

    Returns:
        (B, T, M) float64 array ``covered``; columns 0..M-2 are non-decreasing along t, and so is
        column M-1 when ``monotone``.
    """
    similarity = np.ascontiguousarray(similarity, dtype=np.float64)
    covered = np.empty_like(similarity)
    _batch_ordered_coverage(similarity, bool(monotone), covered)
    return covered
