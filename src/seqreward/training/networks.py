"""Network pieces SB3 does not ship: DrQ-v2's LayerNorm trunk (ORCA's Meta-World learner)."""

from __future__ import annotations

import gymnasium as gym
import torch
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
