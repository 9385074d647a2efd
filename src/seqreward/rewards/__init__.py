"""Rewards: cost (T, M) + coupling -> per-step reward (T,)."""

from seqreward.rewards.sequence import (
    METHODS,
    RewardMethod,
    coupling,
    positive_transform,
    progress_bonus,
    sequence_reward,
)

__all__ = [
    "METHODS",
    "RewardMethod",
    "coupling",
    "positive_transform",
    "progress_bonus",
    "sequence_reward",
]
