"""Registered gymnasium environments and their demonstrations."""

import gymnasium as gym

from seqreward.envs.gridnav import DEMOS, GridNavEnv, ordered_success, parse_demo

if "seqreward/GridNav-v0" not in gym.registry:
    gym.register(id="seqreward/GridNav-v0", entry_point="seqreward.envs.gridnav:GridNavEnv")

__all__ = ["DEMOS", "GridNavEnv", "ordered_success", "parse_demo"]
