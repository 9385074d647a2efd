"""Rewards: cost (T, M) + coupling -> per-step reward (T,)."""

from seqreward.rewards.methods import METHODS, RewardMethod
from seqreward.rewards.sequence import coupling, sequence_reward
from seqreward.rewards.shaping import gate_bonus, positive_transform, progress_bonus

__all__ = [
    "METHODS",
    "RewardMethod",
    "coupling",
    "gate_bonus",
    "positive_transform",
    "progress_bonus",
    "sequence_reward",
]
