"""Registered gymnasium environments and their demonstrations."""

import gymnasium as gym

from seqreward.envs.gridnav import DEMOS, GridNavEnv, parse_demo, visited_in_order

if "seqreward/GridNav-v0" not in gym.registry:
    gym.register(id="seqreward/GridNav-v0", entry_point="seqreward.envs.gridnav:GridNavEnv")

__all__ = ["DEMOS", "GridNavEnv", "parse_demo", "visited_in_order"]
