"""Distances: learner frames (T, ...) and demonstration frames (M, ...) -> cost (T, M)."""

from seqreward.distance.grid import GridDistance, shortest_path_lengths
from seqreward.distance.pose import ALL_GEOMS, ARM_GEOMS, TORSO_GEOM, pose_distance

__all__ = [
    "ALL_GEOMS",
    "ARM_GEOMS",
    "TORSO_GEOM",
    "GridDistance",
    "pose_distance",
    "shortest_path_lengths",
]
