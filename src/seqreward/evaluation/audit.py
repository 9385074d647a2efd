"""Reward audit: which trajectories does each reward make optimal? (``seqreward audit nav``)

On 2D-Navigation every trajectory can be enumerated, so the question an RL run can only answer
noisily has an exact answer: for each method, the discounted return of every distinct path, the
paths that maximise it, and how well those paths follow the demonstration in order. The paper's
Propositions become visible: OT's maximisers include the reversed route (Prop. 2), DTW ties a
path that stalls with the correct one (Prop. 3), and SDTW+ should put the correct path on top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqreward.envs.gridnav import ACTIONS, N_COLS, N_ROWS, START, free_cells, visited_in_order


def all_paths(
    episode_length: int, block_revisits: bool = False, start: tuple[int, int] = START
) -> np.ndarray:
    """Every distinct sequence of cells an episode can produce.

    Returns:
        (N, episode_length, 2) int array of learner frames (the cell after each step), unique and
        sorted.
    """
    free = free_cells()
    frontier = {((start,), frozenset([start]))}
    for _ in range(episode_length):
        grown = set()
        for path, visited in frontier:
            r, c = path[-1]
            for dr, dc in ACTIONS:
                nr, nc = r + dr, c + dc
                target = (nr, nc)
                ok = 0 <= nr < N_ROWS and 0 <= nc < N_COLS and free[nr, nc]
                if ok and block_revisits and target in visited and target != (r, c):
                    ok = False
                cell = target if ok else (r, c)
                grown.add(((*path, cell), visited | {cell}))
        frontier = grown
    paths = sorted({p[1:] for p, _ in frontier})
    return np.array(paths, dtype=np.intp)


@dataclass(frozen=True)
class AuditRow:
    """What one method makes optimal. ``best_*`` describe the return-maximising paths."""

    method: str
    best_return: float
    n_best: int
    best_success_min: float
    best_success_max: float
    example_path: str
    correct_path_rank: int


def audit(
    reward_fn,
    demo: tuple[tuple[int, int], ...],
    methods: list[str],
    episode_length: int = 8,
    discount: float = 0.99,
    block_revisits: bool = False,
    rtol: float = 1e-9,
) -> tuple[int, list[AuditRow]]:
    """Score every path with every method.

    Args:
        reward_fn: ``method -> (frames (B, T, 2) -> rewards (B, T))``.
        demo: the demonstration's cells.
        methods: method names.
        discount: the return's discount factor (PPO's gamma).
        rtol: returns within this relative tolerance of the best count as tied.

    Returns:
        ``(number of paths, one AuditRow per method)``. ``correct_path_rank`` is 1 + the number of
        paths with a strictly higher return than the best fully successful path.
    """
    paths = all_paths(episode_length, block_revisits)
    success = np.array([visited_in_order(map(tuple, p), demo) for p in paths])
    weights = discount ** np.arange(episode_length)
    rows = []
    for method in methods:
        returns = reward_fn(method)(paths) @ weights
        best = returns.max()
        tied = np.isclose(returns, best, rtol=rtol, atol=0)
        example = paths[np.flatnonzero(tied)[0]]
        correct_best = returns[success == 1].max() if (success == 1).any() else -np.inf
        rows.append(
            AuditRow(
                method=method,
                best_return=float(best),
                n_best=int(tied.sum()),
                best_success_min=float(success[tied].min()),
                best_success_max=float(success[tied].max()),
                example_path=" ".join(f"{r},{c}" for r, c in example),
                correct_path_rank=int((returns > correct_best * (1 + rtol)).sum()) + 1,
            )
        )
    return len(paths), rows


__all__ = ["AuditRow", "all_paths", "audit"]
