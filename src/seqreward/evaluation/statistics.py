"""Confidence intervals over seeds and over correlated samples (frames of one rollout), the
interquartile mean and the probability of improvement with rliable's stratified-bootstrap CIs,
and mean learning curves with pointwise bootstrap bands."""

from __future__ import annotations

import warnings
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
    bit for bit, without its per-call overhead: a stratified bootstrap calls it thousands of times.
    """
    flat = np.asarray(scores, dtype=float).ravel()
    cut = int(0.25 * flat.size)
    return float(np.partition(flat, (cut, flat.size - cut - 1))[cut : flat.size - cut].mean())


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
    per_task = []
    for task in range(x.shape[1]):
        a, b = x[:, task], y[:, task]
        if np.array_equal(a, b):
            per_task.append(0.5)
            continue
        greater = np.count_nonzero(a[:, None] > b[None, :])
        ties = np.count_nonzero(a[:, None] == b[None, :])
        per_task.append((greater + 0.5 * ties) / (a.size * b.size))
    return float(np.mean(per_task))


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


def _rliable_intervals(
    score_dict: Mapping[str, Any], func: Any, reps: int, seed: int
) -> dict[str, tuple[float, float, float]]:
    from rliable import library

    # rliable's StratifiedBootstrap draws its run indices from numpy's global RNG (it ignores
    # random_state): seed that too, and put it back, so that a report is reproducible.
    global_state = np.random.get_state()  # noqa: NPY002 (the global RNG rliable draws from)
    np.random.seed(seed)  # noqa: NPY002
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # arch: random_state -> generator
            points, intervals = library.get_interval_estimates(
                score_dict, func, reps=reps, random_state=np.random.RandomState(seed)
            )
    finally:
        np.random.set_state(global_state)  # noqa: NPY002
    return {
        k: (float(points[k][0]), float(intervals[k][0, 0]), float(intervals[k][1, 0]))
        for k in score_dict
    }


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
    estimates = _rliable_intervals(
        dict(matrices), lambda x: np.array([interquartile_mean(x)]), reps, seed
    )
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
    estimates = _rliable_intervals(
        pairs, lambda x, y: np.array([probability_of_improvement(x, y)]), reps, seed
    )
    single = matrices[reference].shape[0] < 2
    return {
        m: (est if not (single and matrices[m].shape[0] < 2) else (est[0], np.nan, np.nan))
        for m, est in estimates.items()
    }


def _undefined_if_single(matrix: np.ndarray, est: tuple[float, float, float]):
    return est if matrix.shape[0] >= 2 else (est[0], float("nan"), float("nan"))
