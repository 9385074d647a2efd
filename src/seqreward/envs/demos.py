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


def load_demo_geoms(task_or_dir: str | Path) -> np.ndarray:
    """(M, 18, 3) geom positions of a shipped task demo (by task name) or of a demo directory."""
    path = Path(task_or_dir)
    if not (path / "geom_xpos.npy").is_file():
        shipped = resources.files("seqreward.envs").joinpath(
            f"{SHIPPED}/{task_or_dir}/geom_xpos.npy"
        )
        if not shipped.is_file():
            raise ValueError(
                f"no demo {task_or_dir!r}: give a shipped task name or a directory written by "
                "`seqreward demo humanoid`."
            )
        with shipped.open("rb") as handle:
            return np.load(handle)
    return np.load(path / "geom_xpos.npy")
