"""Shortest-path distance between cells of a grid with obstacles."""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1))


def shortest_path_lengths(free: np.ndarray) -> np.ndarray:
    """All-pairs shortest-path lengths on a 4-connected grid, by breadth-first search.

    Args:
        free: (R, C) boolean array, True where a cell can be entered.

    Returns:
        (R, C, R, C) float64 array; ``inf`` between cells that do not connect (and from or to
        obstacles).
    """
    n_rows, n_cols = free.shape
    lengths = np.full((n_rows, n_cols, n_rows, n_cols), np.inf)
    for start in zip(*np.nonzero(free), strict=True):
        table = lengths[start]
        table[start] = 0.0
        queue = deque([start])
        while queue:
            r, c = queue.popleft()
            for dr, dc in MOVES:
                nr, nc = r + dr, c + dc
                if (
                    0 <= nr < n_rows
                    and 0 <= nc < n_cols
                    and free[nr, nc]
                    and np.isinf(table[nr, nc])
                ):
                    table[nr, nc] = table[r, c] + 1.0
                    queue.append((nr, nc))
    return lengths


class GridDistance:
    """Cost between learner cells and demonstration cells: the shortest path around obstacles.

    Args:
        free: (R, C) boolean array of enterable cells.

    Attributes:
        max_cost: the largest finite shortest-path length between two free cells, the natural
            scale of the ``linear`` reward transform.
    """

    def __init__(self, free: np.ndarray) -> None:
        self.lengths = shortest_path_lengths(np.asarray(free, dtype=bool))
        finite = self.lengths[np.isfinite(self.lengths)]
        self.max_cost = float(finite.max())

    def __call__(self, learner: Sequence | np.ndarray, demo: Sequence | np.ndarray) -> np.ndarray:
        """learner (..., T, 2) and demo (M, 2) integer cells -> cost (..., T, M)."""
        learner = np.asarray(learner, dtype=np.intp)
        demo = np.asarray(demo, dtype=np.intp)
        cost = self.lengths[
            learner[..., :, None, 0], learner[..., :, None, 1], demo[:, 0], demo[:, 1]
        ]
        if not np.isfinite(cost).all():
            raise ValueError("a learner or demonstration cell is an obstacle or unreachable.")
        return cost
