import itertools

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


def all_alignment_paths(n_rows: int, n_cols: int):
    """Every monotone alignment path from (0, 0) to (n_rows-1, n_cols-1), as 0/1 matrices."""

    def extend(path):
        i, j = path[-1]
        if (i, j) == (n_rows - 1, n_cols - 1):
            yield path
            return
        for di, dj in ((1, 0), (0, 1), (1, 1)):
            if i + di < n_rows and j + dj < n_cols:
                yield from extend([*path, (i + di, j + dj)])

    for path in extend([(0, 0)]):
        matrix = np.zeros((n_rows, n_cols))
        matrix[tuple(zip(*path, strict=True))] = 1.0
        yield matrix


def grid_paths(start, n_steps, n_rows, n_cols, blocked=()):
    """Every sequence of cells after each of n_steps moves (down, right, up, left, stay)."""
    moves = ((1, 0), (0, 1), (-1, 0), (0, -1), (0, 0))
    for actions in itertools.product(range(5), repeat=n_steps):
        r, c = start
        cells = []
        for a in actions:
            nr, nc = r + moves[a][0], c + moves[a][1]
            if 0 <= nr < n_rows and 0 <= nc < n_cols and (nr, nc) not in blocked:
                r, c = nr, nc
            cells.append((r, c))
        yield tuple(cells)
