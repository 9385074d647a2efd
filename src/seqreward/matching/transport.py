r"""Optimal transport between the uniform distributions over learner and demonstration frames.

.. math::
    \mu^* = \arg\min_{\mu \ge 0,\ \mu 1 = 1/T,\ \mu^\top 1 = 1/M}
        \langle C, \mu \rangle - \varepsilon H(\mu)

``reg == 0`` solves the exact linear program with POT's network simplex (``ot.emd``); ``reg > 0``
runs Sinkhorn in the log domain (dual potentials, log-sum-exp), stable for small ``reg``. A
``mask`` forbids cells (their kernel is zero), which is how TemporalOT restricts the plan to a band
around the diagonal.
"""

from __future__ import annotations

import numba
import numpy as np

from seqreward._validation import as_cost_batch, check_non_negative, check_positive

__all__ = ["diagonal_band", "ot_plan"]


@numba.njit(cache=True, nogil=True)
def _sinkhorn_log(cost, allowed, reg, max_iter, tol, plan):  # pragma: no cover
    """One episode: cost (T, M), allowed (T, M) bool -> plan (T, M). Returns iterations used."""
    n_rows, n_cols = cost.shape
    log_a = -np.log(n_rows)
    log_b = -np.log(n_cols)
    f = np.zeros(n_rows)
    g = np.zeros(n_cols)
    scaled = np.empty((n_rows, n_cols))
    for i in range(n_rows):
        for j in range(n_cols):
            scaled[i, j] = -cost[i, j] / reg if allowed[i, j] else -np.inf
    iterations = 0
    for it in range(max_iter):
        iterations = it + 1
        for i in range(n_rows):
            m = -np.inf
            for j in range(n_cols):
                m = max(m, scaled[i, j] + g[j])
            s = 0.0
            for j in range(n_cols):
                s += np.exp(scaled[i, j] + g[j] - m)
            f[i] = log_a - m - np.log(s)
        err = 0.0
        for j in range(n_cols):
            m = -np.inf
            for i in range(n_rows):
                m = max(m, scaled[i, j] + f[i])
            s = 0.0
            for i in range(n_rows):
                s += np.exp(scaled[i, j] + f[i] - m)
            new_g = log_b - m - np.log(s)
            err = max(err, abs(new_g - g[j]))
            g[j] = new_g
        if err < tol:
            break
    for i in range(n_rows):
        for j in range(n_cols):
            plan[i, j] = np.exp(scaled[i, j] + f[i] + g[j])
    return iterations


@numba.njit(cache=True, nogil=True, parallel=True)
def _batch_sinkhorn_log(cost, allowed, reg, max_iter, tol, plans):  # pragma: no cover
    for b in numba.prange(cost.shape[0]):
        _sinkhorn_log(cost[b], allowed, reg, max_iter, tol, plans[b])


def _emd_plans(batch: np.ndarray) -> np.ndarray:
    import ot  # POT: imported here so the module loads fast

    n_batch, n_rows, n_cols = batch.shape
    a = np.full(n_rows, 1.0 / n_rows)
    b = np.full(n_cols, 1.0 / n_cols)
    plans = np.empty((n_batch, n_rows, n_cols))
    for k in range(n_batch):
        plans[k] = ot.emd(a, b, np.ascontiguousarray(batch[k], dtype=np.float64))
    return plans


def diagonal_band(n_learner: int, n_demo: int, width: float) -> np.ndarray:
    """Cells near the time-normalised diagonal, TemporalOT's mask.

    Learner frame t covers the time interval [t/T, (t+1)/T) and demonstration frame j covers
    [j/M, (j+1)/M). A cell is allowed when the two intervals lie within ``width / max(T, M)`` of
    each other, so ``width`` counts frames of the longer sequence: with T == M it is the familiar
    ``|t - j| <= width`` band, and for T = 120, M = 10 each learner frame may match the demo frames
    within ``width`` learner steps of its own time. The band always contains the support of the
    monotone (north-west corner) plan, so uniform marginals stay feasible for any ``width >= 0``.

    Returns:
        (T, M) boolean mask.
    """
    check_non_negative(width, "width")
    margin = width / max(n_learner, n_demo)
    t = np.arange(n_learner)[:, None]
    j = np.arange(n_demo)[None, :]
    # Gap between the intervals: negative when they overlap with positive length, 0 when they
    # only touch. The tiny slack keeps exact touching out despite rounding.
    gap = np.maximum(j / n_demo - (t + 1) / n_learner, t / n_learner - (j + 1) / n_demo)
    return gap < margin - 1e-12


def ot_plan(
    cost: np.ndarray,
    reg: float = 0.0,
    *,
    mask: np.ndarray | None = None,
    max_iter: int = 2000,
    tol: float = 1e-9,
) -> np.ndarray:
    r"""Optimal transport plan with uniform marginals.

    Args:
        cost: (T, M) or (B, T, M) costs, float32 or float64.
        reg: entropic regularisation :math:`\varepsilon`. ``0`` solves the exact problem (POT
            ``ot.emd``); ``> 0`` runs log-domain Sinkhorn.
        mask: optional (T, M) boolean array of allowed cells (Sinkhorn only); see
            :func:`diagonal_band`.
        max_iter: Sinkhorn iteration cap.
        tol: Sinkhorn stops when no dual potential moves by more than ``tol`` (in units of
            ``reg``) in one iteration.

    Returns:
        Plans of the shape of ``cost``: each row sums to 1/T and each column to 1/M.
    """
    batch, single = as_cost_batch(cost)
    reg = check_non_negative(reg, "reg")
    n_batch, n_rows, n_cols = batch.shape
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (n_rows, n_cols):
            raise ValueError(
                f"mask must have shape {(n_rows, n_cols)} to match cost, got {mask.shape}."
            )
        if not (mask.any(axis=1).all() and mask.any(axis=0).all()):
            raise ValueError(
                "mask leaves a learner or demonstration frame with no allowed cell; "
                "every row and column needs at least one True (widen the band)."
            )
        if reg == 0:
            raise ValueError("mask needs entropic OT: pass reg > 0 (e.g. reg=0.01).")
    if reg == 0:
        plans = _emd_plans(batch)
    else:
        if int(max_iter) < 1:
            raise ValueError(f"max_iter must be >= 1, got {max_iter}.")
        check_positive(tol, "tol")
        allowed = np.ones((n_rows, n_cols), dtype=bool) if mask is None else mask
        plans = np.empty((n_batch, n_rows, n_cols))
        _batch_sinkhorn_log(batch, allowed, reg, int(max_iter), float(tol), plans)
    plans = plans.astype(batch.dtype, copy=False)
    return plans[0] if single else plans
