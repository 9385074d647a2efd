"""Training: a policy on an env with an episode-end sequence reward (nav: PPO, humanoid: SAC)."""
