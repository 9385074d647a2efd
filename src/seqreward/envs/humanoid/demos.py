"""Humanoid demonstrations: generate (``seqreward demo humanoid``) and load the shipped ones."""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from seqreward.io import atomic_write, write_json
from seqreward.visual.rendering import RenderSpec

SHIPPED = "data/demos"


@dataclass
class HumanoidDemoConfig:
    """What ``seqreward demo humanoid`` renders.

    Attributes:
        task: a task id of the tasks file (``left-arm-out``, ...).
        tasks_file: a YAML file of user tasks (None: the shipped tasks).
        size: frame side in pixels (None: the shipped encoder's, 64).
        view: field of view, fraction of the default (None: 0.75).
        scene: ``fast`` or ``reflective`` (None: fast).
        cameras: views of a frame, side by side: ``front`` (the release's), ``top``, or
            ``front+top`` (None: both).
    """

    task: str = "left-arm-out"
    tasks_file: str | None = None
    size: int | None = None
    view: float | None = None
    scene: str | None = None
    cameras: str | None = None

    def render_spec(self) -> RenderSpec:
        given = {"size": self.size, "view": self.view, "scene": self.scene}
        given["cameras"] = self.cameras
        return RenderSpec(**{k: v for k, v in given.items() if v is not None})

    def __post_init__(self) -> None:
        self.render_spec()  # a bad render option fails before anything is written


def write_demo_from_config(config: HumanoidDemoConfig, out: str | Path) -> Path:
    """:func:`write_demo` of a :class:`HumanoidDemoConfig` (``seqreward demo humanoid``)."""
    return write_demo(config.task, out, render=config.render_spec(), tasks_file=config.tasks_file)


def write_demo(
    task_name: str,
    out: str | Path,
    render: RenderSpec | None = None,
    tasks_file: str | None = None,
) -> Path:
    """Render the kinematic demonstration of a task into ``out``, as ``render`` says (the
    default: how the shipped encoder's frames are rendered).

    Writes ``geom_xpos.npy`` (10, 18, 3), ``frames.npz`` (``frames``: (10, size, size * views, 3)
    uint8),
    ``demo.gif``, ``demo.mp4`` (when imageio-ffmpeg is installed) and ``demo.json`` (the task
    and the render spec).
    """
    import imageio.v3 as iio

    from seqreward.envs.humanoid.env import get_task, make_demo

    task = get_task(task_name, tasks_file)
    render = render or RenderSpec()
    geoms, frames = make_demo(task, render=render)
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
        out / "demo.json",
        {
            "task": task.name,
            "arm_qpos": list(task.arm_qpos),
            "size": render.size,
            "view": render.view,
            "scene": render.scene,
            "cameras": list(render.cameras),
        },
    )
    return out


def _demo_file(task_or_dir: str | Path, name: str):
    """``name`` in a demo directory, else in the shipped demo of that task; None if neither."""
    local = Path(task_or_dir) / name
    if local.is_file():
        return local
    shipped = resources.files("seqreward.envs.humanoid").joinpath(f"{SHIPPED}/{task_or_dir}/{name}")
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


def stored_render(task_or_dir: str | Path) -> RenderSpec | None:
    """How a demo's stored frames were rendered (its ``demo.json``); None without one. Demos
    written before the spec was recorded were 128 px, full view, reflective scene."""
    file = _demo_file(task_or_dir, "demo.json")
    if file is None:
        return None
    meta = json.loads(file.read_text())
    return RenderSpec(
        int(meta.get("size", 128)),
        float(meta.get("view", 1.0)),
        meta.get("scene", "reflective"),
        tuple(meta.get("cameras", ["front"])),
    )


def load_demo_frames(task_or_dir: str | Path, render: RenderSpec) -> np.ndarray:
    """(M, size, size * views, 3) uint8 frames of a demo (directory or shipped task) rendered as
    ``render`` says: the stored video when it was rendered that way, else afresh from the task
    (the learner's frames and the demo's must come from the same render path)."""
    file = _demo_file(task_or_dir, "frames.npz")
    if file is not None and stored_render(task_or_dir) == render:
        with file.open("rb") as handle:
            return np.load(handle)["frames"]
    from seqreward.envs.humanoid.env import get_task, make_demo

    return make_demo(get_task(str(task_or_dir)), render=render)[1]
