"""Evaluation: ordered success and reward audits."""

from seqreward.evaluation.ordered import ordered_success

__all__ = ["ordered_success"]
