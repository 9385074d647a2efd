"""Integration: episode-end sequence rewards inside Stable-Baselines3 buffers."""

from seqreward.integration.episode_rewards import (
    EpisodeRewardQueue,
    EpisodeRewardVecEnv,
    SequenceReplayBuffer,
    SequenceReward,
    SequenceRolloutBuffer,
)

__all__ = [
    "EpisodeRewardQueue",
    "EpisodeRewardVecEnv",
    "SequenceReplayBuffer",
    "SequenceReward",
    "SequenceRolloutBuffer",
]
