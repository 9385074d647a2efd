"""Episode-end sequence rewards inside Stable-Baselines3, through its extension points.

A sequence reward needs the whole episode, so it cannot be returned by ``env.step``. Three
pieces cooperate, for any gymnasium env and any demonstration:

* :class:`SequenceReward` turns a batch of episodes' frames (B, T, ...) into rewards (B, T):
  a caller-supplied distance -> cost (B, T, M) -> :func:`seqreward.sequence_reward`.
* :class:`EpisodeRewardVecEnv` gives every episode an id, records each env's frame after every
  step (``info[frame_key]``, a function of the observation and info, or the observation itself)
  and tags the step's ``info`` with
  ``episode_id`` and ``episode_step``; when episodes end it scores them in one batched call and
  files the rewards under their episode's id in an :class:`EpisodeRewardLedger` (and puts them in
  ``info["sequence_rewards"]``). The reward it returns per step is the env's own reward only,
  times ``env_reward_weight`` (1: as the env returns it; 0: pure imitation).
* The buffers record the (episode id, step) of every transition they store and *add* the
  episode's reward for that step, looked up by id, before anything learns from it:
  :class:`SequenceRolloutBuffer` (PPO, A2C) in ``compute_returns_and_advantage``;
  :class:`SequenceReplayBuffer` (SAC, TD3, DQN, SBX's CrossQ, which uses SB3's replay buffer)
  when the episode's last step arrives, and ``sample`` never returns a transition without its
  episode's reward.

Guarantees. A transition is trained on only with the reward of its own episode at its own step:
pairing is by identity, never by order, so an early stop, a second ``learn()``, episodes of
different lengths ending at different steps, and buffer wrap-around cannot shift rewards between
episodes. ``reset()`` (which every ``learn(reset_num_timesteps=True)`` calls) starts new ids and
drops every reward no buffer has claimed. Transitions of an episode that never ends inside the
buffer (its last step was lost to an early stop and the env was reset) are never sampled.

Modules: :mod:`~seqreward.integration.scoring` (:class:`SequenceReward`),
:mod:`~seqreward.integration.ledger`, :mod:`~seqreward.integration.vec_env`,
:mod:`~seqreward.integration.buffers`, :mod:`~seqreward.integration.normalisers` (the reward
normalisers refused), and :mod:`~seqreward.integration.episode_rewards` (the classes under the
module path old checkpoints name).
"""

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
