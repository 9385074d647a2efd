"""The reward stages after the coupling: the positive transform of the matching reward and the
progress bonus of the "+" methods (with its optional gate)."""

from __future__ import annotations

import numpy as np


def positive_transform(
    raw: np.ndarray, transform: str = "exp", tau: float = 1.0, max_cost: float | None = None
) -> np.ndarray:
    """Map non-positive matching rewards (negated costs) to non-negative rewards.

    Args:
        raw: array of any shape, typically ``-cost`` averaged under a coupling.
        transform: ``"exp"`` -> ``exp(raw / tau)``; ``"linear"`` -> ``(max_cost + raw) / max_cost``;
            ``"none"`` -> ``raw`` unchanged.

    Returns:
        Array of the shape of ``raw``; in (0, 1] for raw <= 0 (linear: when ``-raw <= max_cost``).
    """
    if transform == "exp":
        return np.exp(raw / tau)
    if transform == "none":
        return raw
    return (max_cost + raw) / max_cost


def progress_bonus(step_rewards: np.ndarray, alignment: np.ndarray, mode: str) -> np.ndarray:
    """The cumulative progress bonus of the paper's Algorithm 1.

    Args:
        step_rewards: (B, T) non-negative matching rewards r.
        alignment: (B, T, M) coupling whose row-wise argmax is the demo frame each step matches.
        mode: ``"forward"`` (progress = a strictly later demo frame than any matched so far) or
            ``"any-change"`` (progress = a different frame than the previous step's).

    Returns:
        (B, T) bonus ``B[t] = sum_{1 <= i <= t, progress at i} r[i-1]``; ``B[0] = 0``.
    """
    matched = np.argmax(alignment, axis=-1)  # (B, T)
    progress = np.zeros(matched.shape, dtype=bool)
    if mode == "forward":
        best_so_far = matched.copy()
        best_so_far[:, 0] = 0  # step 0 is matched to demo frame 0 by the alignment's constraint
        best_so_far = np.maximum.accumulate(best_so_far, axis=1)
        progress[:, 1:] = matched[:, 1:] > best_so_far[:, :-1]
    else:
        progress[:, 1:] = matched[:, 1:] != matched[:, :-1]
    gains = np.zeros_like(step_rewards)
    gains[:, 1:] = np.where(progress[:, 1:], step_rewards[:, :-1], 0.0)
    return np.cumsum(gains, axis=1)


def gate_bonus(bonus: np.ndarray, step_rewards: np.ndarray) -> np.ndarray:
    """Scale the progress bonus by how much of its best match each step still holds.

    Args:
        bonus: (B, T) progress bonus (:func:`progress_bonus`).
        step_rewards: (B, T) non-negative matching rewards r.

    Returns:
        (B, T) ``bonus[t] * r[t] / max_{s <= t} r[s]`` (0 where no step so far has a reward).
    """
    best = np.maximum.accumulate(step_rewards, axis=1)
    held = np.divide(step_rewards, best, out=np.zeros_like(step_rewards), where=best > 0)
    return bonus * held
