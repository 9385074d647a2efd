"""Confidence intervals over seeds and over correlated samples (frames of one rollout)."""

from __future__ import annotations

from collections.abc import Sequence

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
