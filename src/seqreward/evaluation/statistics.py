"""Confidence intervals over seeds and over correlated samples (frames of one rollout), the
interquartile mean and the probability of improvement with rliable's stratified-bootstrap CIs,
and mean learning curves with pointwise bootstrap bands.

The stratified bootstrap is rliable's (``library.get_interval_estimates``, percentile method),
resample for resample: the same run indices drawn from the same MT19937 stream in the same
order, the same statistic, the same percentiles (tests/test_report.py holds the intervals
equal to rliable's bit for bit). It is computed here because rliable calls the statistic once
per resample through arch's bootstrap machinery; here all resamples are one array operation.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from seqreward.errors import UsageError


def bootstrap_mean_ci(
    values: Sequence[float] | np.ndarray,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
    groups: Sequence[int] | np.ndarray | None = None,
) -> tuple[float, float]:
    """Percentile-bootstrap CI of the mean of ``values``; (NaN, NaN) below two groups.

    Without ``groups`` each value is resampled on its own (one score per seed). With ``groups``
    the groups are resampled whole -- a cluster bootstrap, for values that are not independent,
    such as the frames of one rollout -- and each resample's mean is over all of its values, so
    a large group weighs as much as its values do.

    Args:
        values: (n,) scores.
        reps: bootstrap resamples; confidence: the CI's coverage; seed: the resampling RNG.
        groups: (n,) the group (e.g. rollout id) of each value, or None.
    """
    values = np.asarray(values, dtype=float)
    if groups is None:
        sums, counts = values, np.ones_like(values)
    else:
        groups = np.asarray(groups)
        if groups.shape != values.shape:
            raise UsageError(
                f"groups must give one group per value: shape {groups.shape} against values' "
                f"{values.shape}."
            )
        _, index = np.unique(groups, return_inverse=True)
        sums = np.bincount(index, weights=values)
        counts = np.bincount(index).astype(float)
    if sums.size < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, sums.size, (reps, sums.size))
    means = sums[picks].sum(axis=1) / counts[picks].sum(axis=1)
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(means, [tail, 100 - tail])
    return float(low), float(high)


def interquartile_mean(scores: np.ndarray) -> float:
    """The 25%-trimmed mean of all of ``scores`` (runs x tasks), as rliable's ``aggregate_iqm``.

    The same arithmetic as scipy's ``trim_mean`` (one partition, the mean of the middle half),
    bit for bit.
    """
    return float(_batched_iqm(np.asarray(scores, dtype=float)[None])[0])


def _batched_iqm(samples: np.ndarray) -> np.ndarray:
    """(reps, runs, tasks) -> (reps,) the IQM of each resample."""
    flat = samples.reshape(samples.shape[0], -1)
    n = flat.shape[1]
    cut = int(0.25 * n)
    return np.partition(flat, (cut, n - cut - 1), axis=1)[:, cut : n - cut].mean(axis=1)


def probability_of_improvement(scores_x: np.ndarray, scores_y: np.ndarray) -> float:
    """P(X > Y) + P(X = Y) / 2 over all pairs of runs, per task, averaged over tasks.

    rliable's ``probability_of_improvement`` (the Mann-Whitney U statistic over the product of
    the run counts; 0.5 where the two columns are equal), bit for bit: U counted pair by pair is
    the same exact half-integer as U from average ranks.

    Args:
        scores_x: (runs_x, tasks); scores_y: (runs_y, tasks), the same tasks.
    """
    x, y = np.asarray(scores_x, dtype=float), np.asarray(scores_y, dtype=float)
    if x.ndim != 2 or y.ndim != 2 or x.shape[1] != y.shape[1]:
        raise UsageError(
            f"scores_x and scores_y must be (runs, tasks) with the same tasks; got shapes "
            f"{x.shape} and {y.shape}."
        )
    if np.isnan(x).any() or np.isnan(y).any():
        raise UsageError("scores_x and scores_y must not hold NaN; drop the runs without scores.")
    return float(_batched_improvement(x[None], y[None])[0])


def _batched_improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(reps, runs_x, tasks) and (reps, runs_y, tasks) -> (reps,) P(X > Y) of each resample.

    Equal columns need no special case: there the pairs above and below are as many, so the
    count is exactly half of all pairs."""
    greater = (x[:, :, None, :] > y[:, None, :, :]).sum(axis=(1, 2))  # (reps, tasks)
    ties = (x[:, :, None, :] == y[:, None, :, :]).sum(axis=(1, 2))
    per_task = (greater + 0.5 * ties) / (x.shape[1] * y.shape[1])
    return per_task.mean(axis=1)


def curve_band(
    curves: Sequence[tuple[np.ndarray, np.ndarray]],
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Mean learning curve over seeds and its pointwise bootstrap CI.

    Args:
        curves: one ``(steps (S_i,), success (S_i,))`` per seed; evaluated at the union of
            their steps up to the shortest run's last step (linear interpolation between).

    Returns:
        ``(steps (S,), mean (S,), low (S,), high (S,))``; low/high NaN for a single seed.
    """
    end = min(float(steps[-1]) for steps, _ in curves)
    grid = np.unique(np.concatenate([np.asarray(s, float) for s, _ in curves]))
    grid = grid[grid <= end]
    values = np.stack([np.interp(grid, s, v) for s, v in curves])  # (n, S)
    mean = values.mean(axis=0)
    if len(curves) < 2:
        nan = np.full_like(mean, np.nan)
        return grid, mean, nan, nan.copy()
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(curves), (reps, len(curves)))
    means = values[idx].mean(axis=1)  # (reps, S)
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(means, [tail, 100 - tail], axis=0)
    return grid, mean, low, high


def _stratified_intervals(
    score_dict: Mapping[str, np.ndarray | list[np.ndarray]],
    statistic: Any,
    reps: int,
    seed: int,
    confidence: float = 0.95,
) -> dict[str, tuple[float, float, float]]:
    """``{key: (point, low, high)}``: rliable's stratified-bootstrap percentile interval.

    Args:
        score_dict: per key one (runs, tasks) matrix, or a list of them resampled independently
            (rliable's ``StratifiedIndependentBootstrap``).
        statistic: (reps, runs_i, tasks) per matrix -> (reps,).
        reps, seed, confidence: resamples, the MT19937 seed of the stream every key draws from
            in turn (as rliable's ``np.random.seed(seed)``), the CI's coverage.
    """
    stream = np.random.RandomState(seed)  # legacy MT19937: the stream rliable draws from
    alpha = (1.0 - confidence) / 2
    percentiles = np.array([alpha, 1.0 - alpha]) * 100
    estimates = {}
    for key, scores in score_dict.items():
        matrices = [scores] if isinstance(scores, np.ndarray) else list(scores)
        matrices = [np.asarray(m, dtype=float) for m in matrices]
        if len(matrices) == 1:  # one draw of every resample's run indices at once
            runs, tasks = matrices[0].shape
            picks = [stream.choice(runs, (reps, runs, tasks), replace=True)]
        else:  # each resample draws its matrices' indices in turn
            draws = [
                [stream.choice(m.shape[0], m.shape, replace=True) for m in matrices]
                for _ in range(reps)
            ]
            picks = [np.stack(per_matrix) for per_matrix in zip(*draws, strict=True)]
        # resample r, run i, task t: the matrix's run index[r, i, t] of task t
        samples = [
            m[index, np.arange(m.shape[1])] for m, index in zip(matrices, picks, strict=True)
        ]
        values = statistic(*samples)
        low, high = np.percentile(values, list(percentiles))
        point = statistic(*(m[None] for m in matrices))[0]
        estimates[key] = (float(point), float(low), float(high))
    return estimates


def iqm_estimates(
    matrices: Mapping[str, np.ndarray], reps: int = 2000, seed: int = 0
) -> dict[str, tuple[float, float, float]]:
    """IQM over runs x tasks per method with rliable's stratified-bootstrap 95% CI.

    Args:
        matrices: ``{method: (runs, tasks)}`` final scores.

    Returns:
        ``{method: (iqm, low, high)}``; low/high NaN when a method has one run per task (the
        bootstrap then has nothing to resample).
    """
    estimates = _stratified_intervals(dict(matrices), _batched_iqm, reps, seed)
    return {m: _undefined_if_single(matrices[m], est) for m, est in estimates.items()}


def improvement_estimates(
    matrices: Mapping[str, np.ndarray], reference: str, reps: int = 2000, seed: int = 0
) -> dict[str, tuple[float, float, float]]:
    """P(``reference`` > method) per other method, averaged over tasks, with rliable's CI.

    Args:
        matrices: ``{method: (runs, tasks)}``; the reference's and each method's have the same
            tasks, runs may differ.

    Returns:
        ``{method: (probability, low, high)}``; low/high NaN when both have one run per task.
    """
    if reference not in matrices:
        raise UsageError(
            f"reference method {reference!r} has no runs here; choose one of {', '.join(matrices)}."
        )
    pairs = {m: [matrices[reference], x] for m, x in matrices.items() if m != reference}
    if not pairs:
        return {}
    estimates = _stratified_intervals(pairs, _batched_improvement, reps, seed)
    single = matrices[reference].shape[0] < 2
    return {
        m: (est if not (single and matrices[m].shape[0] < 2) else (est[0], np.nan, np.nan))
        for m, est in estimates.items()
    }


def _undefined_if_single(matrix: np.ndarray, est: tuple[float, float, float]):
    return est if matrix.shape[0] >= 2 else (est[0], float("nan"), float("nan"))
