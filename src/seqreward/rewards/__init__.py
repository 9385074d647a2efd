"""Rewards: cost (T, M) + coupling -> per-step reward (T,)."""

from seqreward.rewards.sequence import (
    METHODS,
    RewardMethod,
    coupling,
    gate_bonus,
    positive_transform,
    progress_bonus,
    sequence_reward,
)

__all__ = [
    "METHODS",
    "RewardMethod",
    "coupling",
    "gate_bonus",
    "positive_transform",
    "progress_bonus",
    "sequence_reward",
]
