"""seqreward: dense, temporally consistent rewards from a single demonstration.

Data flows one way: distance (frames -> cost (T, M)) -> matching (cost -> alignment) -> rewards
(alignment -> per-step reward) -> training -> evaluation. The reward library needs only numpy,
numba and POT; training pulls in torch and Stable-Baselines3 lazily.
"""

from seqreward.diagnosis import diagnose
from seqreward.evaluation.ordered import ordered_success
from seqreward.matching import dtw, ot_plan, soft_dtw
from seqreward.rewards import METHODS, coupling, sequence_reward

__version__ = "0.1.0"

__all__ = [
    "METHODS",
    "__version__",
    "coupling",
    "diagnose",
    "dtw",
    "ordered_success",
    "ot_plan",
    "sequence_reward",
    "soft_dtw",
]
