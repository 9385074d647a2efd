"""Look at a reward before training on it: ``seqreward inspect --demo D --rollout R``.

Given a demonstration and one rollout, as state sequences (``.npy``, frames along the first
axis) or videos (MP4/GIF, a ``.npz`` with ``frames``, or a uint8 ``.npy`` of (T, H, W, 3)
images), writes one figure with the frame strips (videos), the cost matrix, every method's
row-normalised coupling and every method's per-step rewards (the paper's Figs. 1, 13, 14), and a
CSV of the rewards. Videos are compared with the visual distance (the visual encoder).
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


def load_states(path: str | Path) -> np.ndarray:
    """(T, ...) float64 states from a ``.npy`` file; a video is an error naming the fix."""
    sequence = load_sequence(path)
    if is_video(sequence):
        raise UsageError(f"{path} is a video; use --distance visual to compare videos.")
    return sequence


def load_demo(demo: str | Path, video: bool, render=None) -> np.ndarray:
    """A demonstration from a path (:func:`load_sequence`) or a shipped humanoid task id:
    its frames (``video``; rendered as ``render``, a ``RenderSpec``, says: default the shipped
    encoder's frames) or its (10, 18, 3) geom positions."""
    if Path(demo).is_file():
        return load_sequence(demo)
    from seqreward.envs.demos import load_demo_geoms

    try:
        geoms = load_demo_geoms(demo)
    except ValueError as error:
        raise UsageError(f"--demo {demo}: not a file, and {error}") from error
    if not video:
        return geoms.astype(np.float64)
    from seqreward.envs.demos import load_demo_frames

    if render is None:
        from seqreward.visual.encoder import load_spec

        render = load_spec().render_spec()
    return load_demo_frames(demo, render)


def state_cost(rollout: np.ndarray, demo: np.ndarray) -> np.ndarray:
    """(T, M) cost: the distance of the registered env whose frames have this shape (the
    humanoid's arm distance for (., 18, 3) geoms), else the Euclidean distance."""
    from seqreward.registry import envs_by_frame_shape

    if rollout.shape[1:] != demo.shape[1:]:
        raise UsageError(
            f"rollout frames {rollout.shape[1:]} and demo frames {demo.shape[1:]} differ in shape."
        )
    for spec in envs_by_frame_shape(rollout.shape[1:]):
        if spec.inspect_cost is not None:
            return spec.inspect_cost(rollout, demo)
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

    n = len(methods) + 1
    strips = [(name, x) for name, x in (("demo", demo), ("rollout", rollout)) if is_video(x)]
    fig = plt.figure(figsize=(max(2.4 * n, 8.0), 6.5 + 1.0 * len(strips)))
    grid = fig.add_gridspec(2 + len(strips), n, height_ratios=[0.45] * len(strips) + [1.3, 1])
    for row, (name, video) in enumerate(strips):
        shown = video[np.linspace(0, len(video) - 1, min(len(video), 12)).astype(int)]
        ax = fig.add_subplot(grid[row, :])
        ax.imshow(np.concatenate(list(shown), axis=1))
        ax.set_axis_off()
        ax.set_title(f"{name} ({len(video)} frames, {len(shown)} shown)", fontsize=9)
    top = len(strips)
    ax = fig.add_subplot(grid[top, 0])
    image = ax.imshow(cost, aspect="auto", cmap="magma")
    fig.colorbar(image, ax=ax, fraction=0.05)
    ax.set_title("cost", fontsize=9)
    ax.set_xlabel("demo frame")
    ax.set_ylabel("learner step")
    for k, m in enumerate(methods, start=1):
        plan = coupling(cost, m, **options)
        ax = fig.add_subplot(grid[top, k])
        ax.imshow(plan / plan.sum(axis=1, keepdims=True), aspect="auto", cmap="viridis")
        ax.set_title(m, fontsize=9)
        ax.set_xlabel("demo frame")
        ax.set_yticks([])
    ax = fig.add_subplot(grid[top + 1, :])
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
