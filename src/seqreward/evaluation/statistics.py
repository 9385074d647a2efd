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
