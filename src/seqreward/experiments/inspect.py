"""Look at a reward before training on it: ``seqreward inspect --demo D --rollout R``.

Given a demonstration and one rollout, as state sequences (``.npy``, frames along the first
axis) or videos (MP4/GIF, a ``.npz`` with ``frames``, or a uint8 ``.npy`` of (T, H, W, 3)
images), writes one figure with the frame strips (videos) or the states drawn in their plane or
space (2-D or 3-D states), the cost matrix, every method's row-normalised coupling and, below
it, its per-step rewards on its own axis (the paper's Figs. 1, 13, 14), and a CSV of the
rewards. Videos are compared with the visual distance (the visual encoder).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.io import save_figure, write_csv
from seqreward.rewards import METHODS, coupling, sequence_reward

VIDEO_SUFFIXES = (".gif", ".mp4", ".webm", ".avi")


def load_sequence(path: str | Path) -> np.ndarray:
    """A demonstration or rollout from disk, frames on axis 0.

    Returns uint8 (T, H, W, 3) images for videos (``.gif``, ``.mp4``, ...; ``.npz`` with a
    ``frames`` array; a uint8 ``.npy`` of that shape), else (T, ...) float64 states (``.npy``).
    """
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"{path} does not exist; give a .npy state sequence or a video.")
    suffix = path.suffix.lower()
    if suffix in VIDEO_SUFFIXES:
        import imageio.v3 as iio

        frames = np.asarray(iio.imread(path, index=None))
        if frames.ndim == 3:  # a single-frame GIF
            frames = frames[None]
        return np.ascontiguousarray(frames[..., :3]).astype(np.uint8)
    if suffix == ".npz":
        with np.load(path) as data:
            if "frames" not in data.files:
                raise UsageError(f"{path} has no 'frames' array (found {data.files}).")
            return data["frames"]
    if suffix != ".npy":
        raise UsageError(
            f"{path}: unsupported file type {suffix!r}; use .npy states or a video "
            f"({', '.join(VIDEO_SUFFIXES)}, .npz with frames)."
        )
    states = np.load(path)
    if is_video(states):
        return states
    if states.ndim < 2 or len(states) == 0:
        raise UsageError(f"{path}: expected (T, d) or (T, ...) states, got shape {states.shape}.")
    return states.astype(np.float64)


def is_video(sequence: np.ndarray) -> bool:
    """True for uint8 (T, H, W, 3) images."""
    return sequence.dtype == np.uint8 and sequence.ndim == 4 and sequence.shape[-1] == 3


def load_demo(demo: str | Path, video: bool, render: Any = None) -> np.ndarray:
    """A demonstration from a path (:func:`load_sequence`) or a task id of a registered env
    whose ``InspectSpec.task_demo`` knows it: its states, or its frames (``video``; rendered as
    ``render``, a ``RenderSpec``, says)."""
    if Path(demo).is_file():
        return load_sequence(demo)
    from seqreward.registry import env_names, get_env

    errors = []
    for name in env_names():
        part = get_env(name).inspect
        if part is None or part.task_demo is None:
            continue
        try:
            return part.task_demo(str(demo), video, render)
        except ValueError as error:
            errors.append(str(error))
    known = f"; {'; '.join(errors)}" if errors else ""
    raise UsageError(f"--demo {demo}: not a file, and no env's task{known}")


def state_cost(rollout: np.ndarray, demo: np.ndarray) -> np.ndarray:
    """(T, M) cost: the distance of the registered env whose frames have this shape (its
    ``InspectSpec``), else the Euclidean distance."""
    from seqreward.registry import envs_by_frame_shape

    if rollout.shape[1:] != demo.shape[1:]:
        raise UsageError(
            f"rollout frames {rollout.shape[1:]} and demo frames {demo.shape[1:]} differ in shape."
        )
    specs = envs_by_frame_shape(rollout.shape[1:])
    if specs:
        return specs[0].inspect.cost(rollout, demo)
    a = rollout.reshape(len(rollout), -1)
    b = demo.reshape(len(demo), -1)
    return np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)


def visual_cost(
    rollout: np.ndarray, demo: np.ndarray, encoder=None, uncertainty: bool = True
) -> np.ndarray:
    """(T, M) visual distance (eq. 5) between two videos (uint8 (T, H, W, 3), (M, H, W, 3))."""
    from seqreward.distance import visual_distance
    from seqreward.visual.encoder import VisualEncoder

    for name, video in (("rollout", rollout), ("demo", demo)):
        if not is_video(video):
            raise UsageError(
                f"--distance visual needs videos; the {name} is {video.dtype} "
                f"{video.shape}, not uint8 (T, H, W, 3) frames."
            )
    if rollout.shape[1:] != demo.shape[1:]:
        raise UsageError(
            f"the rollout's frames {rollout.shape[1:]} and the demo's {demo.shape[1:]} differ: "
            "compare videos rendered the same way (a shipped demo is rendered as the encoder "
            "reads frames; a training run's rollout_frames.npz holds its final episode so, and "
            "`seqreward replay RUN_DIR` writes it for an older run)."
        )
    encoder = encoder or VisualEncoder.load()
    return visual_distance(encoder.encode(rollout), encoder.encode(demo), scale=uncertainty)


def inspect_rewards(
    demo: np.ndarray,
    rollout: np.ndarray,
    out: str | Path,
    methods: list[str] | None = None,
    cost: np.ndarray | None = None,
    **options: Any,
) -> dict[str, np.ndarray]:
    """Write ``inspect.png`` and ``rewards.csv`` into ``out``; returns ``{method: (T,) rewards}``.

    Args:
        demo, rollout: (M, ...) and (T, ...) states, or uint8 videos (shown as frame strips).
        methods: reward methods (default: all).
        cost: (T, M) cost matrix; default :func:`state_cost` (needed for videos: see
            :func:`visual_cost`).
        **options: go to every method (e.g. ``transform="linear", max_cost=6``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = methods or list(METHODS)
    if cost is None:
        cost = state_cost(rollout, demo)
    try:  # the user's methods and options
        rewards = {m: sequence_reward(cost, m, **options) for m in methods}
    except ValueError as error:
        raise UsageError(str(error)) from error
    out = Path(out)
    rows = [{"step": t, **{m: float(rewards[m][t]) for m in methods}} for t in range(len(cost))]
    write_csv(out / "rewards.csv", rows, ["step", *methods])
    fig = inspect_figure(demo, rollout, cost, rewards, options)
    save_figure(out / "inspect.png", fig, dpi=110)
    plt.close(fig)
    return rewards


def _state_points(sequence: np.ndarray) -> np.ndarray | None:
    """(T, 2) or (T, 3) states drawn as points, or None (videos, other dimensions)."""
    if is_video(sequence) or sequence.ndim != 2 or sequence.shape[1] not in (2, 3):
        return None
    return np.asarray(sequence, dtype=np.float64)


def inspect_figure(
    demo: np.ndarray,
    rollout: np.ndarray,
    cost: np.ndarray,
    rewards: dict[str, np.ndarray],
    options: dict[str, Any] | None = None,
) -> Any:
    """The figure of :func:`inspect_rewards`: frame strips (videos) or the demo's and rollout's
    states in their plane or space (2-D or 3-D states), the cost, each method's row-normalised
    coupling and, below it, its per-step rewards on its own axis (the methods' scales differ by
    orders of magnitude). Axes carry labels ``"states"``, ``"cost"``, ``"coupling:<m>"`` and
    ``"rewards:<m>"``."""
    import matplotlib.pyplot as plt

    options = options or {}
    methods = list(rewards)
    n = len(methods) + 1
    strips = [(name, x) for name, x in (("demo", demo), ("rollout", rollout)) if is_video(x)]
    points = [(name, _state_points(x)) for name, x in (("demo", demo), ("rollout", rollout))]
    states = not strips and all(p is not None for _, p in points)
    dims = points[0][1].shape[1] if states else 0
    if states and points[1][1].shape[1] != dims:
        states = False
    top_rows = len(strips) + (1 if states else 0)
    ratios = [0.45] * len(strips) + [1.2] * (1 if states else 0) + [1.3, 1]
    fig = plt.figure(figsize=(max(2.4 * n, 8.0), 6.5 + 1.0 * len(strips) + 3.0 * states))
    grid = fig.add_gridspec(2 + top_rows, n, height_ratios=ratios)
    for row, (name, video) in enumerate(strips):
        shown = video[np.linspace(0, len(video) - 1, min(len(video), 12)).astype(int)]
        ax = fig.add_subplot(grid[row, :], label=f"strip:{name}")
        ax.imshow(np.concatenate(list(shown), axis=1))
        ax.set_axis_off()
        ax.set_title(f"{name} ({len(video)} frames, {len(shown)} shown)", fontsize=9)
    if states:
        kwargs = {"projection": "3d"} if dims == 3 else {}
        ax = fig.add_subplot(grid[len(strips), :], label="states", **kwargs)
        for (name, xy), style in zip(points, ("o-", ".-"), strict=True):
            ax.plot(*xy.T, style, label=f"{name} ({len(xy)} frames)", markersize=4)
            ax.text(*xy[0], " 0", fontsize=7)
            ax.text(*xy[-1], f" {len(xy) - 1}", fontsize=7)
        if dims == 2:
            ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8)
        ax.set_title(f"states ({dims}-D), frames in order (first and last numbered)", fontsize=9)
    top = top_rows
    ax = fig.add_subplot(grid[top, 0], label="cost")
    image = ax.imshow(cost, aspect="auto", cmap="magma")
    fig.colorbar(image, ax=ax, fraction=0.05)
    ax.set_title("cost", fontsize=9)
    ax.set_xlabel("demo frame")
    ax.set_ylabel("learner step")
    for k, m in enumerate(methods, start=1):
        plan = coupling(cost, m, **options)
        ax = fig.add_subplot(grid[top, k], label=f"coupling:{m}")
        ax.imshow(plan / plan.sum(axis=1, keepdims=True), aspect="auto", cmap="viridis")
        ax.set_title(m, fontsize=9)
        ax.set_xlabel("demo frame")
        ax.set_yticks([])
        ax = fig.add_subplot(grid[top + 1, k], label=f"rewards:{m}")
        ax.plot(rewards[m], color=f"C{k - 1}")
        ax.set_title(f"return {rewards[m].sum():.3g}", fontsize=8)
        ax.set_xlabel("learner step")
        ax.tick_params(labelsize=7)
    ax = fig.add_subplot(grid[top + 1, 0], label="note")
    ax.set_axis_off()
    ax.text(
        0.0,
        0.5,
        "per-step rewards:\neach method on its\nown y-axis (scales\n"
        "differ by orders\nof magnitude)",
        fontsize=8,
        va="center",
    )
    fig.suptitle("Row-normalised couplings and per-step rewards", fontsize=10)
    fig.tight_layout()
    return fig
