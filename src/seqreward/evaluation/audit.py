"""Reward audit by policy returns: does each reward pay the expert more than a policy that
stops halfway or never moves? (``seqreward audit ENV`` where trajectories cannot be enumerated,
e.g. Meta-World.)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

# -- ranking policies by their return (any env: ``seqreward audit metaworld``) ----------------


@dataclass(frozen=True)
class PolicyReturnRow:
    """One policy's return under one reward.

    Attributes:
        reward: the reward's label (its method, with the options given to it).
        policy: the policy's name.
        episodes: episodes scored.
        mean_return, std_return: the discounted return over those episodes.
        success: the policy's mean task score per episode (e.g. success steps), for reference.
        rank: 1 for the policy with the highest mean return under this reward.
    """

    reward: str
    policy: str
    episodes: int
    mean_return: float
    std_return: float
    success: float
    rank: int


def rank_policies(
    rewards: Mapping[str, Callable[[np.ndarray], np.ndarray]],
    episodes: Mapping[str, np.ndarray],
    success: Mapping[str, np.ndarray],
    discount: float = 0.99,
) -> list[PolicyReturnRow]:
    """Score every policy's episodes with every reward and rank the policies per reward.

    Args:
        rewards: label -> ``frames (N, T, D) -> per-step rewards (N, T)``.
        episodes: policy -> its episodes' learner frames (N, T, D) (the same T for all).
        success: policy -> (N,) task score of each episode.
        discount: the return's discount (the learner's, 0.99 by default).

    Returns:
        Rows in reward order, then policies from the highest mean return down.
    """
    if not 0.0 < discount <= 1.0:
        raise ValueError(f"discount must be in (0, 1], got {discount}.")
    rows = []
    for label, reward_fn in rewards.items():
        found = []
        for policy, frames in episodes.items():
            per_step = np.asarray(reward_fn(np.asarray(frames)), dtype=np.float64)  # (N, T)
            returns = per_step @ discount ** np.arange(per_step.shape[1])
            found.append((policy, returns, float(np.mean(success[policy]))))
        order = sorted(found, key=lambda item: -item[1].mean())
        for rank, (policy, returns, score) in enumerate(order, start=1):
            rows.append(
                PolicyReturnRow(
                    reward=label,
                    policy=policy,
                    episodes=len(returns),
                    mean_return=float(returns.mean()),
                    std_return=float(returns.std()),
                    success=score,
                    rank=rank,
                )
            )
    return rows
