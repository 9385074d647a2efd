r"""Optimal transport between the uniform distributions over learner and demonstration frames.

.. math::
    \mu^* = \arg\min_{\mu \ge 0,\ \mu 1 = 1/T,\ \mu^\top 1 = 1/M}
        \langle C, \mu \rangle - \varepsilon H(\mu)

``reg == 0`` solves the exact linear program with POT's network simplex (``ot.emd``); ``reg > 0``
runs Sinkhorn in the log domain (dual potentials, log-sum-exp), stable for small ``reg``. Each
iteration updates the demonstration (column) potentials, then the learner (row) potentials, so
the plan's rows always sum to 1/T; every 10 iterations (the first check after iteration 1) it
stops when the column marginals are within ``tol`` (L2 norm) of 1/M. This is the schedule of
TemporalOT's release, which runs it for a fixed 100 iterations. A ``mask`` forbids cells (their
kernel is zero): :func:`temporal_ot_mask` is the release's band, :func:`diagonal_band` a
time-normalised alternative.
"""

from __future__ import annotations

import warnings

import numba
import numpy as np

from seqreward._validation import as_cost_batch, check_non_negative, check_positive

__all__ = ["diagonal_band", "ot_plan", "temporal_ot_mask"]

CHECK_EVERY = 10  # Sinkhorn iterations between marginal checks (TemporalOT's release, POT)


@numba.njit(cache=True, nogil=True)
def _column_error(scaled, f, g, log_b):  # pragma: no cover
    n_rows, n_cols = scaled.shape
    total = 0.0
    for j in range(n_cols):
        s = 0.0
        for i in range(n_rows):
            s += np.exp(scaled[i, j] + f[i] + g[j])
        total += (s - np.exp(log_b)) ** 2
    return np.sqrt(total)


@numba.njit(cache=True, nogil=True)
def _sinkhorn_log(cost, allowed, reg, max_iter, tol, plan):  # pragma: no cover
    """One episode: cost (T, M), allowed (T, M) bool -> plan (T, M). Returns the final column
    marginal error (L2), below ``tol`` when it converged."""
    n_rows, n_cols = cost.shape
    log_a = -np.log(n_rows)
    log_b = -np.log(n_cols)
    f = np.zeros(n_rows)
    g = np.zeros(n_cols)
    scaled = np.empty((n_rows, n_cols))
    for i in range(n_rows):
        for j in range(n_cols):
            scaled[i, j] = -cost[i, j] / reg if allowed[i, j] else -np.inf
    err = np.inf
    checked_last = False
    for it in range(max_iter):
        for j in range(n_cols):
            m = -np.inf
            for i in range(n_rows):
                m = max(m, scaled[i, j] + f[i])
            s = 0.0
            for i in range(n_rows):
                s += np.exp(scaled[i, j] + f[i] - m)
            g[j] = log_b - m - np.log(s)
        for i in range(n_rows):
            m = -np.inf
            for j in range(n_cols):
                m = max(m, scaled[i, j] + g[j])
            s = 0.0
            for j in range(n_cols):
                s += np.exp(scaled[i, j] + g[j] - m)
            f[i] = log_a - m - np.log(s)
        checked_last = it % CHECK_EVERY == 0
        if checked_last:
            err = _column_error(scaled, f, g, log_b)
            if err < tol:
                break
    if not checked_last:
        err = _column_error(scaled, f, g, log_b)
    for i in range(n_rows):
        for j in range(n_cols):
            plan[i, j] = np.exp(scaled[i, j] + f[i] + g[j])
    return err


@numba.njit(cache=True, nogil=True, parallel=True)
def _batch_sinkhorn_log(cost, allowed, reg, max_iter, tol, plans, errors):  # pragma: no cover
    for b in numba.prange(cost.shape[0]):
        errors[b] = _sinkhorn_log(cost[b], allowed, reg, max_iter, tol, plans[b])


def _emd_plans(batch: np.ndarray) -> np.ndarray:
    import ot  # POT: imported here so the module loads fast

    n_batch, n_rows, n_cols = batch.shape
    a = np.full(n_rows, 1.0 / n_rows)
    b = np.full(n_cols, 1.0 / n_cols)
    plans = np.empty((n_batch, n_rows, n_cols))
    for k in range(n_batch):
        plans[k] = ot.emd(a, b, np.ascontiguousarray(batch[k], dtype=np.float64))
    return plans


def temporal_ot_mask(n_learner: int, n_demo: int, width: int) -> np.ndarray:
    """TemporalOT's mask: a band of ``width`` demonstration frames around an even diagonal.

    With ``T >= M`` (the release's case) the learner frames are split into M consecutive runs,
    one per demonstration frame: each run has ``T // M`` frames and the last ``T % M`` runs one
    more. Learner frame t is allowed the demo frames within ``width`` of its run's frame. For
    T = 120, M = 10, width = 10 every cell is allowed.

    With ``T < M`` the release's mask leaves demonstration frames without any allowed cell (it
    clips the band at T columns, so demo frames T..M-1 are never allowed, and the whole mask is
    empty once M >= 2T + width), so its plan means nothing there. We split the other way
    instead, as the ORCA authors' copy of the release does:
    the demo frames form T consecutive runs, one per learner frame, of ``M // T`` frames (the
    last ``M % T`` runs one more), and learner frame t is allowed its run widened by ``width``
    frames on each side.

    Every row and column keeps an allowed cell, but because the leftover runs all sit at the end,
    the band drifts off the time-normalised diagonal and a plan with uniform marginals may not
    exist: for width 0 whenever neither length divides the other, and for the release's own
    T = 88, M = 60, width = 10 (a linear program confirms it; width 14 is the first that works
    there). The release then runs its fixed 100 Sinkhorn iterations anyway (the rows carry 1/T,
    the columns do not reach 1/M), and so do we. :func:`diagonal_band` is always feasible.

    Args:
        n_learner: T, learner frames.
        n_demo: M, demonstration frames.
        width: the band's half-width in demonstration frames, an integer >= 0 (10 in the release).

    Returns:
        (T, M) boolean mask.
    """
    check_non_negative(width, "width")
    if int(width) != width:
        raise ValueError(
            "width counts demonstration frames for TemporalOT's mask: pass an integer, "
            f"got {width}."
        )
    width = int(width)
    n_long, n_short = max(n_learner, n_demo), min(n_learner, n_demo)
    base, extra = divmod(n_long, n_short)
    run_lengths = np.full(n_short, base)
    run_lengths[n_short - extra :] += 1
    run_of = np.repeat(np.arange(n_short), run_lengths)  # (n_long,): which run each frame is in
    if n_learner >= n_demo:
        low = high = run_of  # learner frame t sits on demo frame run_of[t]
    else:
        starts = np.concatenate(([0], np.cumsum(run_lengths)[:-1]))
        low, high = starts, starts + run_lengths - 1  # demo frames of learner frame t's run
    j = np.arange(n_demo)[None, :]
    return (j >= low[:, None] - width) & (j <= high[:, None] + width)


def diagonal_band(n_learner: int, n_demo: int, width: float) -> np.ndarray:
    """Cells near the time-normalised diagonal (an alternative to :func:`temporal_ot_mask`).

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
    warn: bool = True,
) -> np.ndarray:
    r"""Optimal transport plan with uniform marginals.

    Args:
        cost: (T, M) or (B, T, M) costs, float32 or float64.
        reg: entropic regularisation :math:`\varepsilon`. ``0`` solves the exact problem (POT
            ``ot.emd``); ``> 0`` runs log-domain Sinkhorn.
        mask: optional (T, M) boolean array of allowed cells (Sinkhorn only); see
            :func:`temporal_ot_mask` and :func:`diagonal_band`.
        max_iter: Sinkhorn iteration cap.
        tol: Sinkhorn stops when the L2 norm of the column marginals' error is below ``tol``
            (checked every 10 iterations, from the first).
        warn: warn (``UserWarning``) when an episode's Sinkhorn reaches ``max_iter`` before
            ``tol``. Pass False for a deliberately fixed iteration budget (TemporalOT's 100).

    Returns:
        Plans of the shape of ``cost``: each row sums to 1/T and, once converged, each column to
        1/M.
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
        errors = np.empty(n_batch)
        _batch_sinkhorn_log(batch, allowed, reg, int(max_iter), float(tol), plans, errors)
        if warn and not (errors < tol).all():
            warnings.warn(
                f"Sinkhorn did not converge within max_iter={int(max_iter)} iterations: the "
                f"column marginals are still off by more than tol={float(tol):g}. Raise max_iter "
                "(or reg), or loosen tol.",
                stacklevel=2,
            )
    plans = plans.astype(batch.dtype, copy=False)
    return plans[0] if single else plans
