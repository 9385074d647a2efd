r"""Dynamic time warping and soft dynamic time warping on a precomputed cost matrix.

Soft-DTW (Cuturi & Blondel, 2017) replaces the minimum of the DTW recursion by the soft-minimum

.. math::
    R_{i,j} = C_{i,j} + \min{}^\gamma(R_{i-1,j-1}, R_{i-1,j}, R_{i,j-1}),\qquad
    \min{}^\gamma(x) = -\gamma \log \sum_k e^{-x_k/\gamma},

and its gradient with respect to ``C`` is the *expected alignment*: the probability, under the
Gibbs distribution over monotone alignment paths, that cell (i, j) lies on the path. We compute it
with one forward pass that stores, for every cell, the soft-min weights of its three predecessors,
and one backward pass that propagates path probability along those weights. The forward pass works
relative to the smallest predecessor (log-sum-exp shift), so large costs and tiny temperatures stay
finite; the backward pass only multiplies probabilities in [0, 1]. When the whole episode's
``exp(-R / gamma)`` provably fits in float64 (``(T + M) (max|C| / gamma + 1.1) < 600``) an
exp-domain pass computes the same quantities with one exponential and no logarithm per cell,
about 2.5x faster; otherwise the log-domain pass runs. With ``gamma == 0`` the
weights become one-hot (ties prefer the diagonal, then the learner step, then the demonstration
step) and the same passes return the DTW value and its optimal path.
"""

from __future__ import annotations

import numba
import numpy as np

from seqreward._validation import as_cost_batch, check_non_negative

__all__ = ["dtw", "soft_dtw"]


# exp-domain is exact arithmetic on V = exp(-R / gamma) and needs no log per cell; it is safe while
# every V stays inside the float64 range: paths have < T + M cells, each contributing a factor in
# [exp(-|c|/gamma), 3 exp(|c|/gamma)].
_EXP_DOMAIN_LIMIT = 600.0
_PARALLEL_MIN_CELLS = 50_000


@numba.njit(cache=True, nogil=True, fastmath=True)
def _soft_dtw_exp_domain(cost, gamma, alignment, work):  # pragma: no cover
    """One episode in the exp domain. cost (T, M) -> value; alignment (T, M); work (T, M) scratch.

    V[i, j] = exp(-cost[i, j] / gamma) * S[i, j] with S the sum of the three predecessors' V.
    Backward: E[i, j] = V[i, j] * sum over successors s of E[s] / S[s].
    """
    n_rows, n_cols = cost.shape
    v = alignment
    inv_s = work  # 1 / S during the forward pass, then E / S during the backward pass
    neg_inv_gamma = -1.0 / gamma
    v[0, 0] = np.exp(cost[0, 0] * neg_inv_gamma)
    inv_s[0, 0] = 0.0
    for j in range(1, n_cols):
        v[0, j] = np.exp(cost[0, j] * neg_inv_gamma) * v[0, j - 1]
        inv_s[0, j] = 1.0 / v[0, j - 1]
    for i in range(1, n_rows):
        s = v[i - 1, 0]
        left = np.exp(cost[i, 0] * neg_inv_gamma) * s
        v[i, 0] = left
        inv_s[i, 0] = 1.0 / s
        for j in range(1, n_cols):
            s = v[i - 1, j - 1] + v[i - 1, j] + left
            left = np.exp(cost[i, j] * neg_inv_gamma) * s
            v[i, j] = left
            inv_s[i, j] = 1.0 / s
    last_i = n_rows - 1
    last_j = n_cols - 1
    value = -gamma * np.log(v[last_i, last_j])
    alignment[last_i, last_j] = 1.0
    for j in range(last_j - 1, -1, -1):
        e = v[last_i, j] * inv_s[last_i, j + 1]
        alignment[last_i, j] = e
        inv_s[last_i, j] *= e
    for i in range(last_i - 1, -1, -1):
        e = v[i, last_j] * inv_s[i + 1, last_j]
        alignment[i, last_j] = e
        inv_s[i, last_j] *= e
        for j in range(last_j - 1, -1, -1):
            e = v[i, j] * (inv_s[i + 1, j] + inv_s[i, j + 1] + inv_s[i + 1, j + 1])
            alignment[i, j] = e
            inv_s[i, j] *= e
    return value


@numba.njit(cache=True, nogil=True)
def _soft_dtw_log_domain(cost, gamma, alignment, w_diag, w_up, w_left):  # pragma: no cover
    """One episode in the log domain, any gamma >= 0 (0 = hard DTW). Returns the value.

    The forward pass stores each cell's soft-min weights of its three predecessors; the backward
    pass propagates path probability along them. ``alignment`` holds the accumulated costs R
    during the forward pass.
    """
    n_rows, n_cols = cost.shape
    acc = alignment
    acc[0, 0] = cost[0, 0]
    for j in range(1, n_cols):
        acc[0, j] = cost[0, j] + acc[0, j - 1]
        w_diag[0, j] = 0.0
        w_up[0, j] = 0.0
        w_left[0, j] = 1.0
    for i in range(1, n_rows):
        acc[i, 0] = cost[i, 0] + acc[i - 1, 0]
        w_diag[i, 0] = 0.0
        w_up[i, 0] = 1.0
        w_left[i, 0] = 0.0
        for j in range(1, n_cols):
            d = acc[i - 1, j - 1]
            u = acc[i - 1, j]
            left = acc[i, j - 1]
            if gamma == 0.0:
                wd = 1.0 if (d <= u and d <= left) else 0.0
                wu = 1.0 if (wd == 0.0 and u <= left) else 0.0
                wl = 1.0 - wd - wu
                acc[i, j] = cost[i, j] + min(d, min(u, left))
            else:
                m = min(d, min(u, left))
                ed = np.exp((m - d) / gamma)
                eu = np.exp((m - u) / gamma)
                el = np.exp((m - left) / gamma)
                total = ed + eu + el
                acc[i, j] = cost[i, j] + m - gamma * np.log(total)
                wd = ed / total
                wu = eu / total
                wl = el / total
            w_diag[i, j] = wd
            w_up[i, j] = wu
            w_left[i, j] = wl
    value = acc[n_rows - 1, n_cols - 1]
    for i in range(n_rows - 1, -1, -1):
        for j in range(n_cols - 1, -1, -1):
            if i == n_rows - 1 and j == n_cols - 1:
                alignment[i, j] = 1.0
                continue
            p = 0.0
            if i + 1 < n_rows:
                p += alignment[i + 1, j] * w_up[i + 1, j]
                if j + 1 < n_cols:
                    p += alignment[i + 1, j + 1] * w_diag[i + 1, j + 1]
            if j + 1 < n_cols:
                p += alignment[i, j + 1] * w_left[i, j + 1]
            alignment[i, j] = p
    return value


@numba.njit(cache=True, nogil=True)
def _episode(cost, gamma, alignment, w1, w2, w3):  # pragma: no cover
    n_rows, n_cols = cost.shape
    if gamma > 0.0:
        largest = 0.0
        for i in range(n_rows):
            for j in range(n_cols):
                largest = max(largest, abs(cost[i, j]))
        if (n_rows + n_cols) * (largest / gamma + 1.1) < _EXP_DOMAIN_LIMIT:
            return _soft_dtw_exp_domain(cost, gamma, alignment, w1)
    return _soft_dtw_log_domain(cost, gamma, alignment, w1, w2, w3)


@numba.njit(cache=True, nogil=True)
def _single_soft_dtw(cost, gamma, values, alignments):  # pragma: no cover
    shape = cost.shape[1:]
    w1, w2, w3 = np.empty(shape), np.empty(shape), np.empty(shape)
    for b in range(cost.shape[0]):
        values[b] = _episode(cost[b], gamma, alignments[b], w1, w2, w3)


@numba.njit(cache=True, nogil=True, parallel=True)
def _batch_soft_dtw(cost, gamma, values, alignments):  # pragma: no cover
    """cost (B, T, M) -> values (B,), alignments (B, T, M), float64, episodes in parallel."""
    shape = cost.shape[1:]
    for b in numba.prange(cost.shape[0]):
        w1, w2, w3 = np.empty(shape), np.empty(shape), np.empty(shape)
        values[b] = _episode(cost[b], gamma, alignments[b], w1, w2, w3)


def _run(cost: np.ndarray, gamma: float) -> tuple[np.ndarray | float, np.ndarray]:
    batch, single = as_cost_batch(cost)
    n_batch, n_rows, n_cols = batch.shape
    values = np.empty(n_batch)
    alignments = np.empty((n_batch, n_rows, n_cols))
    # Threads pay off only for big batches; small ones (an RL step's few episodes) run serially.
    kernel = (
        _batch_soft_dtw if n_batch > 1 and batch.size >= _PARALLEL_MIN_CELLS else _single_soft_dtw
    )
    kernel(batch, gamma, values, alignments)
    if batch.dtype == np.float32:
        values = values.astype(np.float32)
        alignments = alignments.astype(np.float32)
    if single:
        return values.dtype.type(values[0]), alignments[0]
    return values, alignments


def soft_dtw(cost: np.ndarray, gamma: float = 1.0) -> tuple[np.ndarray | float, np.ndarray]:
    r"""Soft-DTW value and expected alignment of a cost matrix.

    Args:
        cost: (T, M) or (B, T, M) pairwise costs between T learner frames and M demonstration
            frames, float32 or float64.
        gamma: temperature :math:`\gamma \ge 0` of the soft-minimum; ``0`` gives hard DTW.

    Returns:
        ``(value, alignment)``: ``value`` is a scalar, or (B,) for a batch; ``alignment`` has the
        shape of ``cost`` and equals :math:`\partial\, \mathrm{sdtw}_\gamma(C) / \partial C`, the
        expected alignment matrix (like tslearn's ``SoftDTW(C, gamma).grad()``). Every entry lies
        in [0, 1], ``alignment[0, 0] == alignment[-1, -1] == 1`` and every row sums to >= 1.

    Example:
        >>> import numpy as np
        >>> value, alignment = soft_dtw(np.array([[0.0, 1.0], [1.0, 0.0]]), gamma=0.0)
        >>> float(value), alignment.tolist()
        (0.0, [[1.0, 0.0], [0.0, 1.0]])
    """
    return _run(cost, check_non_negative(gamma, "gamma"))


def dtw(cost: np.ndarray) -> tuple[np.ndarray | float, np.ndarray]:
    """Hard DTW value and optimal alignment path.

    Args:
        cost: (T, M) or (B, T, M) pairwise costs, float32 or float64.

    Returns:
        ``(value, alignment)``: ``value`` is the smallest total cost of a monotone path from (0, 0)
        to (T-1, M-1), a scalar or (B,); ``alignment`` has the shape of ``cost`` and is the 0/1
        indicator of one optimal path (ties prefer the diagonal step, then the learner step).
    """
    return _run(cost, 0.0)
