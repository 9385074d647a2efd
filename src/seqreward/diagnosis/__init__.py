"""Which reward for this demonstration? :func:`diagnose` answers before any training.

References (labelled episodes: the demo replayed, stopped, reversed, stalled; or an env's
policies) -> every method x temperature -> the true episode's rank and margin, named flags,
and a recommendation (:mod:`seqreward.diagnosis.core`).
"""

from seqreward.diagnosis.core import (
    FACTORS,
    FLAGS,
    Diagnosis,
    EnvDiagnosis,
    RewardVariant,
    diagnose,
    temperature_grid,
)
from seqreward.diagnosis.references import Reference, demo_references, time_warp

__all__ = [
    "FACTORS",
    "FLAGS",
    "Diagnosis",
    "EnvDiagnosis",
    "Reference",
    "RewardVariant",
    "demo_references",
    "diagnose",
    "temperature_grid",
    "time_warp",
]
