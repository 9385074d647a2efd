"""The classes of episode-end sequence rewards under their first module path (see below why)."""

# SB3 checkpoints pickle classes by module path: a saved model names its buffer class
# (replay_buffer_class, rollout_buffer_class) and its ledger (in the buffer kwargs), a saved replay
# buffer its own class, and checkpoints written before these classes moved to their own modules
# name them all as seqreward.integration.episode_rewards.<Name>. This module keeps those loading;
# new code imports from the defining modules or from seqreward.integration.
from seqreward.integration.buffers import SequenceReplayBuffer, SequenceRolloutBuffer
from seqreward.integration.ledger import EpisodeRewardLedger
from seqreward.integration.scoring import SequenceReward
from seqreward.integration.vec_env import EpisodeRewardVecEnv

__all__ = [
    "EpisodeRewardLedger",
    "EpisodeRewardVecEnv",
    "SequenceReplayBuffer",
    "SequenceReward",
    "SequenceRolloutBuffer",
]
