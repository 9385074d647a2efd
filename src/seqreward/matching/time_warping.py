r"""Dynamic time warping and soft dynamic time warping on a precomputed cost matrix.

Soft-DTW (Cuturi & Blondel, 2017) replaces the minimum of the DTW recursion by the soft-minimum

.. math::
    R_{i,j} = C_{i,j} + \min{}^\gamma(R_{i-1,j-1}, R_{i-1,j}, R_{i,j-1}),\qquad
    \min{}^\gamma(x) = -\gamma \log \sum_k e^{-x_k/\gamma},

and its gradient with respect to ``C`` is the *expected alignment*: the probability, under the
Gibbs distribution over monotone alignment paths, that cell (i, j) lies on the path. Two exact
passes compute value and alignment:

- the **exp domain** (the fast path): ``V = exp(-R / gamma)`` obeys
  ``V[i, j] = e[i, j] (V[i-1, j-1] + V[i-1, j] + V[i, j-1])`` with ``e = exp(-C / gamma)``, one
  exponential (vectorised) and no logarithm per cell, and the backward pass needs no division.
  ``V`` itself leaves the float64 range within a few hundred cells, so every row is cut into
  segments of at most 64 columns and each (row, segment) stores ``V / K`` with its own scale ``K``,
  carried as ``log K``. Sums and products of positive normal floats lose nothing (no cancellation),
  so the pass is exact as long as every stored value stays a normal float far from the float64
  limits; that is checked per segment as it is computed.
- the **log domain** (the fallback, and hard DTW): the forward pass stores, for every cell, the
  soft-min weights of its three predecessors, relative to the smallest one (log-sum-exp shift),
  and the backward pass propagates path probability along those weights. It is finite for any
  costs and temperature; an episode whose exp-domain pass leaves the safe range (tiny gamma, huge
  costs: ``max|C| / gamma > 690``, or a segment spanning more than ~600 in ``R / gamma``) runs here.

With ``gamma == 0`` the weights become one-hot (ties prefer the diagonal, then the learner step,
then the demonstration step) and the log-domain passes return the DTW value and its optimal path.
"""

from __future__ import annotations

import threading

import numba
import numpy as np

from seqreward._validation import as_cost_batch, check_non_negative

__all__ = ["dtw", "soft_dtw"]

# The exp-domain pass runs when exp(+-max|C| / gamma) is a normal float with room to spare.
_EXP_ARG_LIMIT = 690.0
# Every stored W = V / K, and every W divided by its segment's maximum, must lie in this range;
# beyond it the episode is recomputed in the log domain.
_NORMAL_MIN = 1e-290
_NORMAL_MAX = 1e290
# A segment takes over the scale of the segment above it unless that one's maximum left this range.
_RESCALE_BELOW = 1e-30
_RESCALE_ABOVE = 1e30
# Segment width: as wide as _SEGMENT_SPAN / (max|C| / gamma + 1) allows (each step along a row
# changes R / gamma by about max|C| / gamma), within [_MIN_SEGMENT, _MAX_SEGMENT] columns.
_MAX_SEGMENT = 64
_MIN_SEGMENT = 4
_SEGMENT_SPAN = 300.0
_PARALLEL_MIN_CELLS = 50_000
# Scratch of up to this many float64 is kept per thread between calls (fresh pages are slow).
_CACHED_SCRATCH_MAX = 1 << 22
# No nnan/ninf (the range checks must see an overflow to inf), no reassoc in _exp_row (it would
# merge the two halves of ln 2 that keep the range reduction exact).
_FASTMATH = {"contract", "arcp", "nsz", "reassoc"}
_EXP_FASTMATH = {"contract", "nsz"}

_LOG2_E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # ln 2 to 32 bits: k * _LN2_HI is exact for |k| < 2^20
_LN2_LO = 1.90821492927058770002e-10  # ln 2 - _LN2_HI
# Taylor coefficients 1 / n! of exp on |r| <= ln(2) / 2; the degree-13 remainder is < 1e-17.
_C2, _C3, _C4, _C5 = 1 / 2, 1 / 6, 1 / 24, 1 / 120
_C6, _C7, _C8, _C9 = 1 / 720, 1 / 5040, 1 / 40320, 1 / 362880
_C10, _C11, _C12, _C13 = 1 / 3628800, 1 / 39916800, 1 / 479001600, 1 / 6227020800


@numba.njit(cache=True, nogil=True, fastmath=_EXP_FASTMATH)
def _exp_row(src, i, scale, out, bits, two_k):  # pragma: no cover
    """out[i, j] = exp(src[i, j] * scale) for |src * scale| <= 700, to about 1 ulp, in SIMD lanes.

    src (T, M); out (T, M) float64; bits (M,) int64 scratch and two_k (M,) float64, the same memory.
    exp(x) = 2^k exp(r) with k the nearest integer to x / ln 2, r = x - k ln 2 (Cody-Waite, ln 2 in
    two parts) and exp(r) a Taylor polynomial; 2^k is assembled from its exponent bits. libm's exp
    is a scalar call, about 4x slower.
    """
    n = src.shape[1]
    for j in range(n):
        x = src[i, j] * scale
        k = np.floor(x * _LOG2_E + 0.5)
        r = (x - k * _LN2_HI) - k * _LN2_LO
        p = _C13 * r + _C12
        p = p * r + _C11
        p = p * r + _C10
        p = p * r + _C9
        p = p * r + _C8
        p = p * r + _C7
        p = p * r + _C6
        p = p * r + _C5
        p = p * r + _C4
        p = p * r + _C3
        p = p * r + _C2
        p = p * r + 1.0
        out[i, j] = p * r + 1.0
        bits[j] = (np.int64(k) + 1023) << 52
    for j in range(n):
        out[i, j] *= two_k[j]


@numba.njit(cache=True, nogil=True, inline="always")
def _scale_ratio(log_from, log_to):  # pragma: no cover
    """K_from / K_to from the logs of two scales (exactly 1 for the same scale)."""
    return 1.0 if log_from == log_to else np.exp(log_from - log_to)


@numba.njit(cache=True, nogil=True, fastmath=_FASTMATH)
def _soft_dtw_exp_domain(cost, gamma, alignment, work, scales, two_k):  # pragma: no cover
    """One episode in the segment-scaled exp domain; returns ``(ok, value)``, ok False out of range.

    cost (T, M); alignment (T, M) receives W during the forward pass, then the expected alignment E;
    work (T, M) receives e = exp(-cost / gamma), then F = E / S; scales (4, T, n_segments): log K,
    and the factors u, d, l that carry the upper, upper-left and left predecessor's W into a
    segment's scale (d and l reach only its first column; inside a segment d = u and l = 1);
    two_k (M,) float64 scratch.

    Forward: W[i, j] = e[i, j] S[i, j], S[i, j] = u W[i-1, j] + d W[i-1, j-1] + l W[i, j-1].
    Backward: E[i, j] = W[i, j] G[i, j], G[i, j] = sum over the successors s of (the edge's factor)
    F[s], and F[i, j] = E[i, j] / S[i, j] = e[i, j] G[i, j]: no division per cell.
    """
    n_rows, n_cols = cost.shape
    n_seg = scales.shape[2]  # segment s holds columns [s M // n_seg, (s + 1) M // n_seg)
    log_k, up, diag, lft = scales[0], scales[1], scales[2], scales[3]
    w = alignment
    e = work
    neg_inv_gamma = -1.0 / gamma
    bits = two_k.view(np.int64)
    left = 1.0  # the empty path into (0, 0)
    for i in range(n_rows):
        _exp_row(cost, i, neg_inv_gamma, e, bits, two_k)
        for s in range(n_seg):
            j0 = s * n_cols // n_seg
            j1 = (s + 1) * n_cols // n_seg
            if i == 0:
                q = 0.0
                d_in = 0.0
                l_in = 1.0
                lk = 0.0 if s == 0 else log_k[0, s - 1]
                if not (_RESCALE_BELOW <= left <= _RESCALE_ABOVE):
                    lk += np.log(left)
                    l_in = 1.0 / left
                left = e[0, j0] * (l_in * left)
            else:
                above = up[i - 1, s]  # the segment above's maximum, until replaced by its q
                q = 1.0
                lk = log_k[i - 1, s]
                if not (_RESCALE_BELOW <= above <= _RESCALE_ABOVE):
                    q = 1.0 / above
                    lk += np.log(above)
                if s == 0:
                    d_in = 0.0
                    l_in = 0.0
                    left = e[i, 0] * (q * w[i - 1, 0])
                else:
                    d_in = _scale_ratio(log_k[i - 1, s - 1], lk)
                    l_in = _scale_ratio(log_k[i, s - 1], lk)
                    left = e[i, j0] * (q * w[i - 1, j0] + d_in * w[i - 1, j0 - 1] + l_in * left)
            w[i, j0] = left
            lo = left
            hi = left
            if i == 0:
                for j in range(j0 + 1, j1):
                    left = e[0, j] * left
                    w[0, j] = left
                    lo = min(lo, left)
                    hi = max(hi, left)
            else:
                for j in range(j0 + 1, j1):
                    left = e[i, j] * (q * (w[i - 1, j - 1] + w[i - 1, j]) + left)
                    w[i, j] = left
                    lo = min(lo, left)
                    hi = max(hi, left)
            # Each S holds the upper term, >= lo / hi of the row above: a normal float, so whatever
            # the other terms lose to underflow is below rounding.
            if not (lo >= _NORMAL_MIN and hi <= _NORMAL_MAX and lo >= hi * _NORMAL_MIN):
                return False, 0.0
            if i > 0:
                up[i - 1, s] = q
            up[i, s] = hi
            log_k[i, s] = lk
            diag[i, s] = d_in
            lft[i, s] = l_in
    last_i = n_rows - 1
    last_j = n_cols - 1
    value = -gamma * (np.log(w[last_i, last_j]) + log_k[last_i, n_seg - 1])
    f = e
    for i in range(last_i, -1, -1):
        for s in range(n_seg - 1, -1, -1):
            j0 = s * n_cols // n_seg
            j1 = (s + 1) * n_cols // n_seg
            j = j1 - 1  # the segment's last column: its successors may lie in the next segment
            if i == last_i and j == last_j:
                g = 1.0 / w[i, j]
            else:
                g = 0.0
                if j < last_j:
                    g += lft[i, s + 1] * f[i, j + 1]
                if i < last_i:
                    g += up[i, s] * f[i + 1, j]
                    if j < last_j:
                        g += diag[i + 1, s + 1] * f[i + 1, j + 1]
            w[i, j] *= g
            fr = f[i, j] * g  # F of the right neighbour, carried in a register
            f[i, j] = fr
            if i == last_i:
                for j in range(j1 - 2, j0 - 1, -1):
                    w[i, j] *= fr
                    fr = f[i, j] * fr
                    f[i, j] = fr
            else:
                q = up[i, s]
                for j in range(j1 - 2, j0 - 1, -1):
                    g = q * (f[i + 1, j] + f[i + 1, j + 1]) + fr
                    w[i, j] *= g
                    fr = f[i, j] * g
                    f[i, j] = fr
    return True, value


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


def _scratch_size(n_rows: int, n_cols: int) -> int:
    """float64 scratch one episode needs: work (T, M), scales (4, T, <= M / 4 segments), (M,)."""
    return n_rows * n_cols + 4 * n_rows * -(-n_cols // _MIN_SEGMENT) + n_cols


@numba.njit(cache=True, nogil=True)
def _n_segments(steepness, n_cols):  # pragma: no cover
    """How many segments the exp-domain pass cuts a row of n_cols into, for max|C| / gamma."""
    width = max(_MIN_SEGMENT, min(_MAX_SEGMENT, int(_SEGMENT_SPAN / (steepness + 1.0))))
    return -(-n_cols // width)


@numba.njit(cache=True, nogil=True)
def _episode(cost, gamma, alignment, scratch):  # pragma: no cover
    """One episode, cost (T, M) -> value; alignment (T, M); scratch (>= _scratch_size,) float64.

    Runs the exp-domain pass when it stays in range, else the log-domain pass.
    """
    n_rows, n_cols = cost.shape
    n_cells = n_rows * n_cols
    work = scratch[:n_cells].reshape((n_rows, n_cols))
    if gamma > 0.0:
        largest = 0.0
        for i in range(n_rows):
            for j in range(n_cols):
                largest = max(largest, abs(cost[i, j]))
        if largest / gamma <= _EXP_ARG_LIMIT:
            n_seg = _n_segments(largest / gamma, n_cols)
            scales = scratch[n_cells : n_cells + 4 * n_rows * n_seg].reshape((4, n_rows, n_seg))
            two_k = scratch[n_cells + 4 * n_rows * n_seg :][:n_cols]
            ok, value = _soft_dtw_exp_domain(cost, gamma, alignment, work, scales, two_k)
            if ok:
                return value
    w_up, w_left = np.empty((n_rows, n_cols)), np.empty((n_rows, n_cols))
    return _soft_dtw_log_domain(cost, gamma, alignment, work, w_up, w_left)


@numba.njit(cache=True, nogil=True)
def _serial_soft_dtw(cost, gamma, values, alignments, scratch):  # pragma: no cover
    """cost (B, T, M) -> values (B,), alignments (B, T, M), float64, one episode after another."""
    for b in range(cost.shape[0]):
        values[b] = _episode(cost[b], gamma, alignments[b], scratch)


@numba.njit(cache=True, nogil=True, parallel=True)
def _parallel_soft_dtw(cost, gamma, values, alignments, n_chunks, scratch_size):  # pragma: no cover
    """Like _serial_soft_dtw, the batch split into n_chunks contiguous chunks run in parallel."""
    n_batch = cost.shape[0]
    for chunk in numba.prange(n_chunks):
        scratch = np.empty(scratch_size)
        for b in range(chunk * n_batch // n_chunks, (chunk + 1) * n_batch // n_chunks):
            values[b] = _episode(cost[b], gamma, alignments[b], scratch)


_thread_scratch = threading.local()


def _scratch(size: int) -> np.ndarray:
    """A float64 scratch buffer of at least ``size``, reused by the calling thread when small."""
    if size > _CACHED_SCRATCH_MAX:
        return np.empty(size)
    buffer = getattr(_thread_scratch, "buffer", None)
    if buffer is None or buffer.size < size:
        buffer = _thread_scratch.buffer = np.empty(size)
    return buffer


def _run(cost: np.ndarray, gamma: float) -> tuple[np.ndarray | float, np.ndarray]:
    batch, single = as_cost_batch(cost)
    n_batch, n_rows, n_cols = batch.shape
    values = np.empty(n_batch)
    alignments = np.empty((n_batch, n_rows, n_cols))
    # Threads pay off only for big batches; small ones (an RL step's few episodes) run serially.
    scratch_size = _scratch_size(n_rows, n_cols)
    if n_batch > 1 and batch.size >= _PARALLEL_MIN_CELLS:
        n_chunks = min(n_batch, numba.get_num_threads())
        _parallel_soft_dtw(batch, gamma, values, alignments, n_chunks, scratch_size)
    else:
        _serial_soft_dtw(batch, gamma, values, alignments, _scratch(scratch_size))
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
