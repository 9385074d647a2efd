"""Shortest-path distance between cells of a grid with obstacles."""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

MOVES = ((1, 0), (0, 1), (-1, 0), (0, -1))


def breadth_first(
    free: np.ndarray, start: tuple[int, int], moves: Sequence[tuple[int, int]] = MOVES
) -> dict[tuple[int, int], tuple[tuple[int, int] | None, int]]:
    """Breadth-first search of a 4-connected grid from ``start``, moves tried in ``moves`` order.

    Args:
        free: (R, C) boolean array, True where a cell can be entered.
        start: the (row, col) cell the search starts from.
        moves: the (row, col) steps tried from each cell, in order.

    Returns:
        ``{cell: (the cell it was first reached from, its path length)}`` for every cell
        reachable from ``start`` (``start`` itself: ``(None, 0)``), in the order reached.
    """
    n_rows, n_cols = free.shape
    reached: dict[tuple[int, int], tuple[tuple[int, int] | None, int]] = {start: (None, 0)}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        length = reached[cell][1]
        for dr, dc in moves:
            nxt = (cell[0] + dr, cell[1] + dc)
            inside = 0 <= nxt[0] < n_rows and 0 <= nxt[1] < n_cols
            if inside and free[nxt] and nxt not in reached:
                reached[nxt] = (cell, length + 1)
                queue.append(nxt)
    return reached


def shortest_path(
    free: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    moves: Sequence[tuple[int, int]] = MOVES,
) -> list[tuple[int, int]]:
    """The cells after each move of a shortest path from ``start`` to ``goal`` (``goal``
    included, ``start`` not; empty when they are the same cell), ties broken by ``moves``
    order as :func:`breadth_first` reaches cells. Raises ValueError when ``goal`` cannot be
    reached."""
    reached = breadth_first(free, start, moves)
    if goal not in reached:
        raise ValueError(f"cell {goal} cannot be reached from {start}.")
    path = []
    cell: tuple[int, int] | None = goal
    while cell is not None and cell != start:
        path.append(cell)
        cell = reached[cell][0]
    return path[::-1]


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
        start = (int(start[0]), int(start[1]))
        for cell, (_, length) in breadth_first(free, start).items():
            lengths[start][cell] = float(length)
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
