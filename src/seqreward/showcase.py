"""A one-minute tour of the reward library on a 2D toy demonstration.

The demonstration walks an L-shaped route through five waypoints. Three learners are scored by
every method: one that follows the route in order, the same frames reversed, and one that lingers
at the first waypoint. Rewards that respect order rank them in that order; OT cannot separate the
first two (the paper's Proposition 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from seqreward.io import save_figure, write_csv, write_json
from seqreward.rewards import METHODS, coupling, sequence_reward

WAYPOINTS = np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0], [4.0, 2.0], [4.0, 4.0]])


def _route(n_frames: int) -> np.ndarray:
    """(n_frames, 2) points at constant speed along the waypoints, ending on the last one."""
    segments = np.linalg.norm(np.diff(WAYPOINTS, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(segments)])
    s = np.linspace(0.0, arc[-1], n_frames)
    return np.stack([np.interp(s, arc, WAYPOINTS[:, k]) for k in range(2)], axis=1)


def learners(n_frames: int = 24) -> dict[str, np.ndarray]:
    """The three learner trajectories, each (n_frames, 2)."""
    in_order = _route(n_frames)
    lingering = np.repeat(WAYPOINTS[1:2], n_frames, axis=0)
    lingering[-3:] = _route(n_frames)[-3:]
    return {"in-order": in_order, "reversed": in_order[::-1].copy(), "lingering": lingering}


def run(out_dir: str | Path, n_frames: int = 24) -> dict[str, dict[str, float]]:
    """Score the learners with every method; write ``rewards.csv``, ``totals.json`` and
    ``showcase.png`` to ``out_dir``. Returns ``{method: {learner: total reward}}``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    demo = WAYPOINTS[1:]  # the start is not a demonstration frame
    trajectories = learners(n_frames)
    costs = {
        name: np.linalg.norm(frames[:, None, :] - demo[None, :, :], axis=-1)
        for name, frames in trajectories.items()
    }
    totals: dict[str, dict[str, float]] = {}
    rows = []
    rewards_of: dict[str, dict[str, np.ndarray]] = {}
    for method in METHODS:
        rewards_of[method] = {name: sequence_reward(c, method) for name, c in costs.items()}
        totals[method] = {name: float(r.sum()) for name, r in rewards_of[method].items()}
        for name, rewards in rewards_of[method].items():
            rows += [
                {"method": method, "learner": name, "step": t, "reward": float(r)}
                for t, r in enumerate(rewards)
            ]
    write_csv(out_dir / "rewards.csv", rows, ["method", "learner", "step", "reward"])
    write_json(out_dir / "totals.json", totals)

    methods = list(METHODS)
    fig, axes = plt.subplots(3, len(methods), figsize=(3.0 * len(methods), 8.5))
    for k, method in enumerate(methods):
        plan = coupling(costs["in-order"], method)
        axes[0, k].imshow(plan / plan.sum(axis=1, keepdims=True), aspect="auto", cmap="viridis")
        axes[0, k].set_title(f"{method}\n{METHODS[method].summary}", fontsize=8)
        axes[0, k].set_xlabel("demo frame")
        axes[0, k].set_ylabel("learner step")
        for name, rewards in rewards_of[method].items():
            axes[1, k].plot(rewards, label=name)
        axes[1, k].set_xlabel("learner step")
        axes[1, k].set_ylabel("reward")
        names = list(totals[method])
        axes[2, k].bar(names, [totals[method][n] for n in names], color=["C0", "C1", "C2"])
        axes[2, k].set_ylabel("episode return")
        axes[2, k].tick_params(axis="x", labelrotation=30, labelsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.suptitle("Row-normalised coupling (in-order learner), per-step rewards, returns")
    fig.tight_layout()
    save_figure(out_dir / "showcase.png", fig, dpi=110)
    plt.close(fig)
    return totals
