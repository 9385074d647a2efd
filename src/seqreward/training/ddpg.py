"""DrQ-v2's DDPG on the state, as ORCA's release trains it on Meta-World: the pieces SB3 lacks."""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor


class LayerNormTrunk(BaseFeaturesExtractor):
    """Linear -> LayerNorm -> tanh: (B, obs_dim) -> (B, width), the trunk DrQ-v2's actor and
    critics each put in front of their MLPs (ORCA's state learner: width 50)."""

    def __init__(self, observation_space: gym.spaces.Box, width: int = 50) -> None:
        super().__init__(observation_space, features_dim=width)
        size = int(observation_space.shape[0])
        self.trunk = torch.nn.Sequential(
            torch.nn.Linear(size, width), torch.nn.LayerNorm(width), torch.nn.Tanh()
        )

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.trunk(observations)


class DrQDDPG(TD3):
    """SB3's TD3 configured as DrQ-v2's DDPG by :func:`~seqreward.training.common.
    off_policy_model` (twin critics, the actor updated every step), plus critic-only updates.

    Attributes:
        critic_only_updates: the next this many gradient steps update the critics alone (ORCA
            runs 6,000 after its reward switch). Neither the actor nor the target networks move
            in them: TD3 moves its targets with its actor. Saved with the model, so a resumed
            run finishes what is left.
    """

    critic_only_updates: int = 0

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        critic_only = min(int(self.critic_only_updates), gradient_steps)
        if critic_only:
            delay = self.policy_delay
            # no update count in (n, n + critic_only] is a multiple of this: no actor step
            self.policy_delay = self._n_updates + critic_only + 1
            try:
                super().train(critic_only, batch_size)
            finally:
                self.policy_delay = delay
            self.critic_only_updates -= critic_only
        if gradient_steps > critic_only:
            super().train(gradient_steps - critic_only, batch_size)
