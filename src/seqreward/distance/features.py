r"""Costs between feature vectors, and the context cost every method can use.

:func:`cosine_distance` is TemporalOT's per-frame cost between encoder features,
``1 - <x, y> / (|x| |y|)``. :func:`context_cost` averages any per-frame cost over forward-shifted
frames, as TemporalOT's release does with 3 frames:

.. math::
    C^{(k)}[t, j] = \frac{1}{k} \sum_{i=0}^{k-1} C[\min(t+i, T-1),\ \min(j+i, M-1)]

Both sequences shift together (frame t with its next ``k - 1`` frames is compared with frame j and
its next ``k - 1`` frames), and a shift past the end repeats the last frame, exactly as the release
builds its context observations. ``k = 1`` is the per-frame cost.
"""

from __future__ import annotations

import numpy as np

__all__ = ["context_cost", "cosine_distance"]


def cosine_distance(learner: np.ndarray, demo: np.ndarray) -> np.ndarray:
    """Cosine distance between feature vectors.

    Args:
        learner: (..., T, d) features.
        demo: (M, d) features.

    Returns:
        (..., T, M) float64 costs ``1 - cos(learner[t], demo[j])``, in [0, 2].
    """
    x = np.asarray(learner, dtype=np.float64)
    y = np.asarray(demo, dtype=np.float64)
    if x.ndim < 2 or y.ndim != 2 or x.shape[-1] != y.shape[-1]:
        raise ValueError(
            "cosine_distance takes learner (..., T, d) and demo (M, d) with the same d, got "
            f"shapes {x.shape} and {y.shape}."
        )
    x_norm = np.linalg.norm(x, axis=-1)
    y_norm = np.linalg.norm(y, axis=-1)
    for name, norm in (("learner", x_norm), ("demo", y_norm)):
        if not (norm > 0).all():
            raise ValueError(
                f"{name} has a zero feature vector; the cosine distance is undefined for it "
                "(use a Euclidean distance, or features that are never all zero)."
            )
    cos = (x @ y.T) / (x_norm[..., :, None] * y_norm)
    return 1.0 - cos


def context_cost(cost: np.ndarray, context: int) -> np.ndarray:
    """Mean of the cost over ``context`` forward-shifted frames of both sequences.

    Args:
        cost: (..., T, M) per-frame costs.
        context: number of frames, >= 1 (TemporalOT's release uses 3; 1 returns ``cost``).

    Returns:
        (..., T, M) float64 ``mean_{i < context} cost[..., min(t+i, T-1), min(j+i, M-1)]``.
    """
    if isinstance(context, bool) or int(context) != context or context < 1:
        raise ValueError(
            f"context must be an integer >= 1 (frames to average over), got {context}."
        )
    cost = np.asarray(cost, dtype=np.float64)
    context = int(context)
    if context == 1:
        return cost
    n_rows, n_cols = cost.shape[-2:]
    rows = np.arange(n_rows)
    cols = np.arange(n_cols)
    total = np.zeros_like(cost)
    for shift in range(context):
        r = np.minimum(rows + shift, n_rows - 1)
        c = np.minimum(cols + shift, n_cols - 1)
        total += cost[..., r[:, None], c[None, :]]
    return total / context
