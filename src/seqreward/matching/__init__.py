"""Matching: cost matrix (T, M) -> coupling or alignment (T, M)."""

from seqreward.matching.coverage import ordered_coverage
from seqreward.matching.open_end import open_end_soft_dtw
from seqreward.matching.time_warping import dtw, soft_dtw
from seqreward.matching.transport import diagonal_band, ot_plan, temporal_ot_mask

__all__ = [
    "diagonal_band",
    "dtw",
    "open_end_soft_dtw",
    "ordered_coverage",
    "ot_plan",
    "soft_dtw",
    "temporal_ot_mask",
]
