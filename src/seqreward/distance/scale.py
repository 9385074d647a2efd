"""The cost scale of a demonstration: what one demonstrated step costs under a distance."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["demo_cost_scale"]


def demo_cost_scale(demo: np.ndarray, distance: Callable[..., np.ndarray]) -> float:
    """The median cost between neighbouring demonstration frames, frames that repeat left out.

    This is the cost of being one demonstrated step behind or ahead: the resolution at which a
    reward must tell progress from standing still. Every temperature that divides a cost
    (soft-DTW's gamma, the exp transform's tau, ORCA's tau, TemporalOT's eps) is meaningful
    only relative to it: a gamma of 5 smooths over a handful of steps on a grid of unit cells,
    and over the whole task when costs are centimetres. Unlike the mean cost of a learner
    episode against the demo, it needs no learner, does not grow with the demo's length or the
    distance the task travels, and is robust to a few large jumps (the median).

    Args:
        demo: (M, ...) frames, M >= 2, in the space ``distance`` compares.
        distance: ``(learner (B, T, ...), demo (M, ...)) -> cost (B, T, M)``.

    Returns:
        The scale, > 0.

    Raises:
        ValueError: when the demo has fewer than two frames or never moves.
    """
    demo = np.asarray(demo)
    if demo.ndim < 2 or len(demo) < 2:
        raise ValueError(
            f"demo must be (M, ...) frames with M >= 2 to have a cost scale, got shape "
            f"{demo.shape}."
        )
    cost = np.asarray(distance(demo[None], demo), dtype=np.float64)[0]  # (M, M)
    steps = np.diagonal(cost, offset=1)
    moving = steps[steps > 0]
    if not moving.size or not np.isfinite(moving).all():
        raise ValueError(
            "the demo's neighbouring frames cost 0 or a non-finite value under this distance "
            "(the demo never moves, or the distance is broken): no cost scale; give the "
            "temperatures explicitly."
        )
    return float(np.median(moving))
