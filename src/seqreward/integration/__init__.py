"""Integration: episode-end sequence rewards inside Stable-Baselines3 buffers."""

from seqreward.integration.episode_rewards import (
    EpisodeRewardLedger,
    EpisodeRewardVecEnv,
    SequenceReplayBuffer,
    SequenceReward,
    SequenceRolloutBuffer,
)

__all__ = [
    "EpisodeRewardLedger",
    "EpisodeRewardVecEnv",
    "SequenceReplayBuffer",
    "SequenceReward",
    "SequenceRolloutBuffer",
]
