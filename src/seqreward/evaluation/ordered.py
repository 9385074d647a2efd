"""Ordered success: how much of the demonstration the learner matched, in order."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from seqreward.distance.pose import ARM_GEOMS

STANDING_HEIGHT = 1.1  # the metric's torso-height threshold (the documentation's sources.md)
LAST_EVALUATIONS = 3  # evaluations averaged at the end of a run beside the final one


def ordered_success(
    learner_geoms: np.ndarray,
    demo_geoms: np.ndarray,
    torso_height: np.ndarray,
    *,
    threshold: float = 0.5,
    run_length: int = 3,
    min_height: float = STANDING_HEIGHT,
    geoms: slice = ARM_GEOMS,
) -> float:
    """The paper's humanoid success metric (plain reading: the documentation's sources.md).

    A demonstration frame is matched when, for ``run_length`` consecutive steps, the learner
    stands (``torso_height > min_height``) and ``exp(-||learner - demo||_F) > threshold`` on the
    selected geoms. Frames must be matched in order: the steps are scanned once, counting the
    consecutive steps that match the next unmatched frame; when the count reaches
    ``run_length`` that frame is matched and counting starts afresh for the next one.

    Args:
        learner_geoms: (T, 18, 3) torso-relative geom positions of the learner.
        demo_geoms: (M, 18, 3) the demonstration's.
        torso_height: (T,) torso height of the learner.

    Returns:
        The fraction of demonstration frames matched, in [0, 1].
    """
    learner = np.asarray(learner_geoms, dtype=np.float64)
    demo = np.asarray(demo_geoms, dtype=np.float64)
    height = np.asarray(torso_height, dtype=np.float64)
    if learner.ndim != 3 or demo.ndim != 3 or learner.shape[1:] != demo.shape[1:]:
        raise ValueError(
            f"learner_geoms (T, G, 3) and demo_geoms (M, G, 3) must agree, got {learner.shape} "
            f"and {demo.shape}."
        )
    if height.shape != (len(learner),):
        raise ValueError(f"torso_height must have shape ({len(learner)},), got {height.shape}.")
    if int(run_length) < 1:
        raise ValueError(f"run_length must be >= 1, got {run_length}.")
    if len(demo) == 0:
        raise ValueError("demo_geoms has no frames.")
    diff = learner[:, None, geoms, :] - demo[None, :, geoms, :]
    close = np.exp(-np.sqrt(np.square(diff).sum(axis=(-1, -2)))) > threshold  # (T, M)
    close &= (height > min_height)[:, None]
    matched, streak = 0, 0
    for t in range(len(learner)):
        if matched == len(demo):
            break
        streak = streak + 1 if close[t, matched] else 0
        if streak >= run_length:
            matched += 1
            streak = 0
    return matched / len(demo)


def tail_mean(values: Sequence[float] | np.ndarray, n: int = LAST_EVALUATIONS) -> float:
    """Mean of the last ``n`` values (all of them when there are fewer); NaN when empty.

    Args:
        values: (E,) one score per evaluation, in order.
    """
    values = np.asarray(values, dtype=np.float64)
    if int(n) < 1:
        raise ValueError(f"n must be >= 1, got {n}.")
    return float(values[-int(n) :].mean()) if values.size else float("nan")
