"""Distances: learner frames (..., T, ...) and demonstration frames (M, ...) -> cost (..., T, M)."""

from seqreward.distance.euclidean import euclidean_distance, squared_euclidean_distance
from seqreward.distance.features import context_cost, cosine_distance
from seqreward.distance.grid import GridDistance, shortest_path_lengths
from seqreward.distance.pose import ALL_GEOMS, ARM_GEOMS, TORSO_GEOM, pose_distance
from seqreward.distance.scale import demo_cost_scale
from seqreward.distance.visual import encoding_confidence, uncertainty, visual_distance

__all__ = [
    "ALL_GEOMS",
    "ARM_GEOMS",
    "TORSO_GEOM",
    "GridDistance",
    "context_cost",
    "cosine_distance",
    "demo_cost_scale",
    "encoding_confidence",
    "euclidean_distance",
    "pose_distance",
    "shortest_path_lengths",
    "squared_euclidean_distance",
    "uncertainty",
    "visual_distance",
]
