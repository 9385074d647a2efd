"""The humanoid's evaluation scores: the paper's ordered success of an episode beside whether
the humanoid stayed up (the standing-aware numbers of a run's metrics)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from seqreward.evaluation.ordered import STANDING_HEIGHT, ordered_success


@dataclass(frozen=True)
class EpisodeScore:
    """The paper's score of one evaluation episode and whether the humanoid stayed up.

    Attributes:
        success: :func:`ordered_success` (the paper's headline metric, unchanged).
        standing_fraction: fraction of the episode's steps with the torso above the height.
        ends_standing: the torso is still above the height at the last step.
        standing_success: ``success`` if the episode ends standing, else 0 -- the paper's score
            counted only for a humanoid that matched the poses *and* is still up.
    """

    success: float
    standing_fraction: float
    ends_standing: bool

    def __post_init__(self) -> None:
        for name in ("success", "standing_fraction"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must lie in [0, 1], got {getattr(self, name)}.")

    @property
    def standing_success(self) -> float:
        return self.success if self.ends_standing else 0.0


def score_episode(
    learner_geoms: np.ndarray,
    demo_geoms: np.ndarray,
    torso_height: np.ndarray,
    *,
    min_height: float = STANDING_HEIGHT,
    **options: Any,
) -> EpisodeScore:
    """Ordered success of one episode beside the standing-aware numbers.

    Args:
        learner_geoms: (T, 18, 3) torso-relative geom positions of the learner.
        demo_geoms: (M, 18, 3) the demonstration's.
        torso_height: (T,) torso height of the learner.
        min_height: the standing threshold, for the success metric and the standing numbers.
        options: further :func:`ordered_success` options (``threshold``, ``run_length``, ...).
    """
    height = np.asarray(torso_height, dtype=np.float64)
    if height.size == 0:
        raise ValueError("torso_height has no steps; score_episode needs a whole episode.")
    success = ordered_success(learner_geoms, demo_geoms, height, min_height=min_height, **options)
    up = height > min_height
    return EpisodeScore(float(success), float(up.mean()), bool(up[-1]))
