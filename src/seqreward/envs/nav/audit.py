"""Reward audit on 2D-Navigation: which trajectories does each reward make optimal?
(``seqreward audit nav``)

Every trajectory of the grid can be enumerated, so the question an RL run can only answer
noisily has an exact answer: for each method, the discounted return of every distinct path, the
paths that maximise it, and how well those paths follow the demonstration in order. The paper's
Propositions become visible: OT's maximisers include the reversed route (Prop. 2), DTW ties a
path that stalls with the correct one (Prop. 3), and SDTW+ should put the correct path on top.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqreward.envs.nav.env import ACTIONS, N_COLS, N_ROWS, START, free_cells, visited_in_order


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


def action_sequences(
    episode_length: int, block_revisits: bool = False, start: tuple[int, int] = START
) -> np.ndarray:
    """The cells produced by every one of the ``5 ** episode_length`` action sequences.

    Row ``k`` is the action sequence whose base-5 digits, most significant first, are the
    actions (``ACTIONS`` order), so reshaping a per-row array to ``(5,) * episode_length`` gives
    the action tree with the first action on axis 0.

    Returns:
        (5 ** episode_length, episode_length, 2) int array of learner frames.
    """
    if not 1 <= episode_length <= 10:
        raise ValueError(
            f"episode_length must be in [1, 10] for the action tree (5 ** {episode_length} "
            "leaves); use all_paths for distinct paths."
        )
    n_actions = len(ACTIONS)
    free = free_cells()
    moves = np.array(ACTIONS, dtype=np.intp)
    codes = np.arange(n_actions**episode_length)
    cells = np.tile(np.array(start, dtype=np.intp), (len(codes), 1))
    visited = np.zeros((len(codes), N_ROWS, N_COLS), dtype=bool)
    rows = np.arange(len(codes))
    visited[rows, cells[:, 0], cells[:, 1]] = True
    out = np.empty((len(codes), episode_length, 2), dtype=np.intp)
    for t in range(episode_length):
        action = (codes // n_actions ** (episode_length - 1 - t)) % n_actions
        target = cells + moves[action]
        inside = (
            (target[:, 0] >= 0)
            & (target[:, 0] < N_ROWS)
            & (target[:, 1] >= 0)
            & (target[:, 1] < N_COLS)
        )
        clipped = np.clip(target, 0, [N_ROWS - 1, N_COLS - 1])
        ok = inside & free[clipped[:, 0], clipped[:, 1]]
        if block_revisits:
            moved = (target != cells).any(axis=1)
            ok &= ~(visited[rows, clipped[:, 0], clipped[:, 1]] & moved)
        cells = np.where(ok[:, None], target, cells)
        visited[rows, cells[:, 0], cells[:, 1]] = True
        out[:, t] = cells
    return out


@dataclass(frozen=True)
class SoftOptimalRow:
    """The entropy-regularised optimum of one method at one temperature ``alpha``.

    ``first_move``: the soft-optimal policy's probabilities of the first action (``ACTIONS``
    order: down, right, up, left, stay). ``greedy_*``: the path that takes the most probable
    action at every step and its ordered success. ``expected_success``: the ordered success
    averaged over the soft-optimal policy's paths. ``soft_value``: the root's soft value.
    """

    method: str
    alpha: float
    first_move: tuple[float, ...]
    greedy_path: str
    greedy_success: float
    expected_success: float
    soft_value: float


def soft_backup(leaf_values: np.ndarray, alpha: float) -> list[np.ndarray]:
    """Soft values of every node of a full tree, from its leaves up.

    ``V(leaf) = G(leaf)``; ``V(h) = alpha * log sum_a exp(V(h + a) / alpha)`` (``max`` when
    alpha is 0): the optimum of the return plus alpha times each visited node's policy entropy
    (the entropy is not discounted). For alpha -> 0 it is the hard return-maximiser.

    Args:
        leaf_values: (A,) * depth array, the return of every leaf (axis d = the action at d).
        alpha: temperature >= 0.

    Returns:
        ``values[d]``: (A,) * d array of soft values at depth d, ``values[depth]`` = the leaves.
    """
    if alpha < 0:
        raise ValueError(f"alpha must be >= 0, got {alpha}.")
    values = [np.asarray(leaf_values, dtype=np.float64)]
    for _ in range(values[0].ndim):
        q = values[0]
        if alpha == 0:
            v = q.max(axis=-1)
        else:
            top = q.max(axis=-1, keepdims=True)
            v = top[..., 0] + alpha * np.log(np.exp((q - top) / alpha).sum(axis=-1))
        values.insert(0, v)
    return values


def soft_policy(values: list[np.ndarray], depth: int, alpha: float) -> np.ndarray:
    """(A,) * (depth + 1) array: the soft-optimal probability of each action at each node of
    ``depth`` (argmax, ties split evenly, when alpha is 0)."""
    q = values[depth + 1]
    if alpha == 0:
        best = np.isclose(q, q.max(axis=-1, keepdims=True), rtol=1e-12, atol=0)
        return best / best.sum(axis=-1, keepdims=True)
    z = np.exp((q - q.max(axis=-1, keepdims=True)) / alpha)
    return z / z.sum(axis=-1, keepdims=True)


def _distinct_paths(sequences: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of ``sequences`` (L, T, 2) in lexicographic order, (P, T, 2), and
    each row's index among them, (L,): ``np.unique(axis=0)``'s answer, from one integer per
    path (its cells as the digits of a base-``N_ROWS * N_COLS`` number, fits in 64 bits for
    the tree's ``T <= 10``), ~50x faster than comparing rows."""
    cells = sequences[..., 0] * N_COLS + sequences[..., 1]  # (L, T) cell indices
    key = np.zeros(len(cells), dtype=np.int64)
    for column in cells.T:
        key = key * (N_ROWS * N_COLS) + column
    _, first, leaf_path = np.unique(key, return_index=True, return_inverse=True)
    return sequences[first], leaf_path.reshape(-1)


def soft_optimal_audit(
    reward_fn,
    demo: tuple[tuple[int, int], ...],
    methods: list[str],
    alphas: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1, 0.05, 0.01),
    episode_length: int = 8,
    discount: float = 0.99,
    block_revisits: bool = False,
) -> list[SoftOptimalRow]:
    """The exact entropy-regularised optimum over the whole action tree, per method and alpha.

    Every one of the ``5 ** episode_length`` action sequences is a leaf whose value is the
    discounted return of its path under the method's reward (computed once per distinct path,
    in one batched call). :func:`soft_backup` gives the soft-optimal policy, which is what an
    ideal entropy-regularised learner (PPO's ``ent_coef`` = alpha) would converge to.

    Args:
        reward_fn: ``method -> (frames (B, T, 2) -> rewards (B, T))``.
        demo: the demonstration's cells.
        methods: method names.
        alphas: temperatures (entropy weights).

    Returns:
        One :class:`SoftOptimalRow` per (method, alpha), methods outer.
    """
    sequences = action_sequences(episode_length, block_revisits)
    paths, leaf_path = _distinct_paths(sequences)
    success = np.array([visited_in_order(map(tuple, p), demo) for p in paths])
    tree = (len(ACTIONS),) * episode_length
    leaf_success = success[leaf_path].reshape(tree)
    weights = discount ** np.arange(episode_length)
    rows = []
    for method in methods:
        returns = reward_fn(method)(paths) @ weights
        leaf_values = returns[leaf_path].reshape(tree)
        for alpha in alphas:
            values = soft_backup(leaf_values, float(alpha))
            reach = np.ones(())
            node: tuple[int, ...] = ()
            for depth in range(episode_length):
                policy = soft_policy(values, depth, float(alpha))
                reach = reach[..., None] * policy
                node = (*node, int(np.argmax(values[depth + 1][node])))
            greedy = sequences[np.ravel_multi_index(node, tree)]
            rows.append(
                SoftOptimalRow(
                    method=method,
                    alpha=float(alpha),
                    first_move=tuple(float(p) for p in soft_policy(values, 0, float(alpha))),
                    greedy_path=" ".join(f"{r},{c}" for r, c in greedy),
                    greedy_success=float(visited_in_order(map(tuple, greedy), demo)),
                    expected_success=float((reach * leaf_success).sum()),
                    soft_value=float(values[0]),
                )
            )
    return rows


__all__ = [
    "AuditRow",
    "SoftOptimalRow",
    "action_sequences",
    "all_paths",
    "audit",
    "soft_backup",
    "soft_optimal_audit",
    "soft_policy",
]
