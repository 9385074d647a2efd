"""Distances: learner frames (T, ...) and demonstration frames (M, ...) -> cost (T, M)."""

from seqreward.distance.grid import GridDistance, shortest_path_lengths

__all__ = ["GridDistance", "shortest_path_lengths"]
