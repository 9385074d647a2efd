"""Look at a reward before training on it: ``seqreward inspect --demo D --rollout R``.

Given a demonstration and one rollout as state sequences (``.npy``, frames along the first axis),
writes one figure with the cost matrix, every method's row-normalised coupling and every method's
per-step rewards (the paper's Figs. 1, 13, 14), and a CSV of the rewards.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from seqreward.distance import pose_distance
from seqreward.io import save_figure, write_csv
from seqreward.rewards import METHODS, coupling, sequence_reward

VIDEO_SUFFIXES = (".gif", ".mp4", ".webm", ".avi")


def load_states(path: str | Path) -> np.ndarray:
    """(T, ...) float64 states from a ``.npy`` file (humanoid ``(T, 18, 3)`` geoms included)."""
    path = Path(path)
    if path.suffix.lower() in VIDEO_SUFFIXES:
        raise ValueError(
            f"{path} is a video; videos need --distance visual, which needs the visual encoder "
            "(not available yet). Pass a .npy state sequence instead."
        )
    if path.suffix.lower() != ".npy" or not path.is_file():
        raise ValueError(f"{path} is not an existing .npy file of states (frames on axis 0).")
    states = np.load(path)
    if states.ndim < 2 or len(states) == 0:
        raise ValueError(f"{path}: expected (T, d) or (T, ...) states, got shape {states.shape}.")
    return states.astype(np.float64)


def state_cost(rollout: np.ndarray, demo: np.ndarray) -> np.ndarray:
    """(T, M) cost: the humanoid arm distance for (., 18, 3) geoms, else Euclidean distance."""
    if rollout.shape[1:] != demo.shape[1:]:
        raise ValueError(
            f"rollout frames {rollout.shape[1:]} and demo frames {demo.shape[1:]} differ in shape."
        )
    if rollout.shape[1:] == (18, 3):
        return pose_distance(rollout, demo)
    a = rollout.reshape(len(rollout), -1)
    b = demo.reshape(len(demo), -1)
    return np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)


def inspect_rewards(
    demo: np.ndarray,
    rollout: np.ndarray,
    out: str | Path,
    methods: list[str] | None = None,
    **options: Any,
) -> dict[str, np.ndarray]:
    """Write ``inspect.png`` and ``rewards.csv`` into ``out``; returns ``{method: (T,) rewards}``.

    ``options`` (e.g. ``transform="linear", max_cost=6``) go to every method.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = methods or list(METHODS)
    cost = state_cost(rollout, demo)
    rewards = {m: sequence_reward(cost, m, **options) for m in methods}
    out = Path(out)
    rows = [{"step": t, **{m: float(rewards[m][t]) for m in methods}} for t in range(len(cost))]
    write_csv(out / "rewards.csv", rows, ["step", *methods])

    n = len(methods) + 1
    fig = plt.figure(figsize=(2.4 * n, 6.5))
    grid = fig.add_gridspec(2, n, height_ratios=[1.3, 1])
    ax = fig.add_subplot(grid[0, 0])
    image = ax.imshow(cost, aspect="auto", cmap="magma")
    fig.colorbar(image, ax=ax, fraction=0.05)
    ax.set_title("cost", fontsize=9)
    ax.set_xlabel("demo frame")
    ax.set_ylabel("learner step")
    for k, m in enumerate(methods, start=1):
        plan = coupling(cost, m, **options)
        ax = fig.add_subplot(grid[0, k])
        ax.imshow(plan / plan.sum(axis=1, keepdims=True), aspect="auto", cmap="viridis")
        ax.set_title(m, fontsize=9)
        ax.set_xlabel("demo frame")
        ax.set_yticks([])
    ax = fig.add_subplot(grid[1, :])
    for k, m in enumerate(methods):
        ax.plot(rewards[m], label=f"{m} (return {rewards[m].sum():.2f})", color=f"C{k}")
    ax.set_xlabel("learner step")
    ax.set_ylabel("reward")
    ax.legend(fontsize=8, ncol=min(4, len(methods)))
    fig.suptitle("Row-normalised couplings and per-step rewards", fontsize=10)
    fig.tight_layout()
    save_figure(out / "inspect.png", fig, dpi=110)
    plt.close(fig)
    return rewards
