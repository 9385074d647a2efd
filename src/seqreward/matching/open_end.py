r"""Open-end DTW and soft-DTW: the learner episode aligned with a *prefix* of the demonstration.

A time limit can cut an episode before the demonstration could be finished. The open-end
variant (as in subsequence DTW with a free end) keeps every constraint of DTW but the last one:
paths run from (0, 0) to (T-1, j) for *any* demo frame j, so the episode is matched to the
demonstration's first j+1 frames and is not charged for the frames it had no time to reach.

With :math:`R` the usual soft-DTW recursion, the open-end value is the soft-minimum over the
last row, :math:`\min{}^\gamma_j R_{T-1, j}`, and its gradient (the expected alignment) is the
usual backward pass seeded with the soft-min weights of the last row instead of a one at
(T-1, M-1). ``gamma == 0`` is hard open-end DTW (ties prefer the earliest end frame).
"""

from __future__ import annotations

import numba
import numpy as np

from seqreward._validation import as_cost_batch, check_non_negative

__all__ = ["open_end_soft_dtw"]


@numba.njit(cache=True, nogil=True)
def _open_end_episode(cost, gamma, alignment, acc, w_diag, w_up, w_left):  # pragma: no cover
    """cost (T, M) -> open-end value; alignment (T, M) the expected (or optimal) alignment."""
    n_rows, n_cols = cost.shape
    acc[0, 0] = cost[0, 0]
    for j in range(1, n_cols):
        acc[0, j] = cost[0, j] + acc[0, j - 1]
        w_diag[0, j], w_up[0, j], w_left[0, j] = 0.0, 0.0, 1.0
    for i in range(1, n_rows):
        acc[i, 0] = cost[i, 0] + acc[i - 1, 0]
        w_diag[i, 0], w_up[i, 0], w_left[i, 0] = 0.0, 1.0, 0.0
        for j in range(1, n_cols):
            d, u, left = acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]
            m = min(d, min(u, left))
            if gamma == 0.0:
                wd = 1.0 if d == m else 0.0
                wu = 1.0 if (wd == 0.0 and u == m) else 0.0
                wl = 1.0 - wd - wu
                acc[i, j] = cost[i, j] + m
            else:
                ed, eu, el = (
                    np.exp((m - d) / gamma),
                    np.exp((m - u) / gamma),
                    np.exp((m - left) / gamma),
                )
                total = ed + eu + el
                acc[i, j] = cost[i, j] + m - gamma * np.log(total)
                wd, wu, wl = ed / total, eu / total, el / total
            w_diag[i, j], w_up[i, j], w_left[i, j] = wd, wu, wl
    last = n_rows - 1
    best = acc[last, 0]
    for j in range(1, n_cols):
        best = min(best, acc[last, j])
    end = np.zeros(n_cols)  # probability that the path ends at (T-1, j)
    if gamma == 0.0:
        for j in range(n_cols):
            if acc[last, j] == best:
                end[j] = 1.0
                break
        value = best
    else:
        total = 0.0
        for j in range(n_cols):
            end[j] = np.exp((best - acc[last, j]) / gamma)
            total += end[j]
        for j in range(n_cols):
            end[j] /= total
        value = best - gamma * np.log(total)
    for i in range(last, -1, -1):
        for j in range(n_cols - 1, -1, -1):
            p = end[j] if i == last else 0.0
            if i + 1 < n_rows:
                p += alignment[i + 1, j] * w_up[i + 1, j]
                if j + 1 < n_cols:
                    p += alignment[i + 1, j + 1] * w_diag[i + 1, j + 1]
            if j + 1 < n_cols:
                p += alignment[i, j + 1] * w_left[i, j + 1]
            alignment[i, j] = p
    return value


@numba.njit(cache=True, nogil=True)
def _open_end_batch(cost, gamma, values, alignments):  # pragma: no cover
    shape = cost.shape[1:]
    acc, w1, w2, w3 = np.empty(shape), np.empty(shape), np.empty(shape), np.empty(shape)
    for b in range(cost.shape[0]):
        values[b] = _open_end_episode(cost[b], gamma, alignments[b], acc, w1, w2, w3)


def open_end_soft_dtw(
    cost: np.ndarray, gamma: float = 1.0
) -> tuple[np.ndarray | float, np.ndarray]:
    r"""Open-end soft-DTW value and expected alignment (``gamma=0``: open-end DTW).

    Args:
        cost: (T, M) or (B, T, M) pairwise costs between T learner frames and M demonstration
            frames, float32 or float64.
        gamma: soft-minimum temperature :math:`\gamma \ge 0`; 0 gives hard open-end DTW.

    Returns:
        ``(value, alignment)``: ``value`` (scalar or (B,)) is the soft-minimum, over monotone
        paths from (0, 0) to (T-1, j) for any j, of the path cost; ``alignment`` has the shape of
        ``cost``: each cell's probability of lying on the path (hard: the 0/1 optimal path).
        ``alignment[0, 0] == 1`` and the last row sums to >= 1; columns past the path's end are
        zero.

    Example:
        >>> import numpy as np
        >>> value, alignment = open_end_soft_dtw(np.array([[0.0, 1.0, 5.0], [1.0, 0.0, 5.0]]), 0)
        >>> float(value), alignment.tolist()
        (0.0, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    """
    gamma = check_non_negative(gamma, "gamma")
    batch, single = as_cost_batch(cost)
    values = np.empty(batch.shape[0])
    alignments = np.empty(batch.shape)
    _open_end_batch(batch.astype(np.float64, copy=False), gamma, values, alignments)
    if batch.dtype == np.float32:
        values, alignments = values.astype(np.float32), alignments.astype(np.float32)
    if single:
        return values.dtype.type(values[0]), alignments[0]
    return values, alignments
