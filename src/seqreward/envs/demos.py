"""Humanoid demonstrations: generate (``seqreward demo humanoid``) and load the shipped ones."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from seqreward.io import atomic_write, write_json

SHIPPED = "data/demos"


def write_demo(
    task_name: str, out: str | Path, size: int = 128, tasks_file: str | None = None
) -> Path:
    """Render the kinematic demonstration of a task into ``out``.

    Writes ``geom_xpos.npy`` (10, 18, 3), ``frames.npz`` (``frames``: (10, size, size, 3) uint8),
    ``demo.gif``, ``demo.mp4`` (when imageio-ffmpeg is installed) and ``demo.json``.
    """
    import imageio.v3 as iio

    from seqreward.envs.humanoid import get_task, make_demo

    task = get_task(task_name, tasks_file)
    geoms, frames = make_demo(task, size=size)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "geom_xpos.npy", lambda tmp: np.save(tmp, geoms))
    atomic_write(out / "frames.npz", lambda tmp: np.savez_compressed(tmp, frames=frames))
    atomic_write(out / "demo.gif", lambda tmp: iio.imwrite(tmp, list(frames), duration=200, loop=0))
    try:
        atomic_write(out / "demo.mp4", lambda tmp: iio.imwrite(tmp, frames, fps=5, codec="libx264"))
    except Exception:  # no ffmpeg plugin: the GIF is enough
        (out / "demo.mp4").unlink(missing_ok=True)
    write_json(
        out / "demo.json", {"task": task.name, "arm_qpos": list(task.arm_qpos), "size": size}
    )
    return out


def _demo_file(task_or_dir: str | Path, name: str):
    """``name`` in a demo directory, else in the shipped demo of that task; None if neither."""
    local = Path(task_or_dir) / name
    if local.is_file():
        return local
    shipped = resources.files("seqreward.envs").joinpath(f"{SHIPPED}/{task_or_dir}/{name}")
    return shipped if shipped.is_file() else None


def load_demo_geoms(task_or_dir: str | Path) -> np.ndarray:
    """(M, 18, 3) geom positions of a shipped task demo (by task name) or of a demo directory."""
    file = _demo_file(task_or_dir, "geom_xpos.npy")
    if file is None:
        raise ValueError(
            f"no demo {task_or_dir!r}: give a shipped task name or a directory written by "
            "`seqreward demo humanoid`."
        )
    with file.open("rb") as handle:
        return np.load(handle)


def load_demo_frames(task_or_dir: str | Path, size: int) -> np.ndarray:
    """(M, size, size, 3) uint8 frames of a demo (directory or shipped task); rendered afresh
    from the task when no stored video has that size."""
    file = _demo_file(task_or_dir, "frames.npz")
    if file is not None:
        with file.open("rb") as handle:
            frames = np.load(handle)["frames"]
        if frames.shape[1] == size:
            return frames
    from seqreward.envs.humanoid import get_task, make_demo

    return make_demo(get_task(str(task_or_dir)), size=size)[1]
