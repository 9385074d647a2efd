"""Humanoid sequence-following on MuJoCo ``Humanoid-v4`` (the paper's main experiment).

Differences from gymnasium's ``Humanoid-v4``, all from the paper and the authors' release:

* spawned upright with the torso at ``qpos[2] = 1.3`` (arms curled toward the chest), small reset
  noise as in v4;
* no termination when unhealthy; every episode lasts ``episode_length`` (120) steps of
  ``frame_skip`` 5 and then terminates (the normalised time step is the observation's last entry);
* reward: the stability reward ``exp(-(z - 1.3)^2) - 0.1 * sum(ctrl^2)``; the sequence reward is
  added at episode end from ``info["geom_xpos"]``;
* the release's camera (distance 3.5, azimuth 180, elevation -10, looking at (0.25, 0, 1.25); a
  free camera, as gymnasium's renderer makes it) and fast headless rendering: shadows and
  multisampling off, through one ``mujoco.Renderer`` per env (:class:`RenderSpec` says how a frame
  is rendered: its size, the camera's field of view, the scene and the cameras). A frame can hold
  more than one view (``cameras``, side by side): the release's ``front`` camera cannot see how
  far forward or back an arm is, which a ``top`` camera sees directly.

``info["geom_xpos"]`` is the (18, 3) array of geom positions relative to the torso geom (index 1),
the privileged state the state distance and the success metric use; arms are geoms 12-17.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from fractions import Fraction
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the mujoco import

from gymnasium.envs.mujoco.humanoid_v4 import HumanoidEnv

from seqreward.distance.pose import TORSO_GEOM
from seqreward.visual.rendering import (
    CAMERA,
    CAMERAS,
    DEFAULT_FOVY,
    RenderSpec,
    check_cameras,
)

ARM_QPOS = slice(18, 24)
SPAWN_HEIGHT = 1.3


def _render_model(model, view: float, scene: str):
    """A copy of ``model`` with the visual settings of ``view`` and ``scene`` (the env's physics
    model is untouched)."""
    import copy

    import mujoco

    model = copy.deepcopy(model)
    model.vis.global_.fovy = float(
        2.0 * np.degrees(np.arctan(view * np.tan(np.radians(DEFAULT_FOVY / 2.0))))
    )
    if scene == "fast":
        model.vis.quality.numslices = 8
        model.vis.quality.numstacks = 4
        # MuJoCo draws a plane as a grid of quads `size[2]` apart (0.125 m: ~100k quads on the
        # 40 m floor), and software rasterisation pays per quad: ~3 ms a frame at any
        # resolution. Under the model's directional light one quad looks the same (at most 1/255
        # on 0.02% of the pixels) and renders ~6x faster (0.53 ms at 64 px).
        planes = model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
        model.geom_size[planes, 2] = 2.0 * model.geom_size[planes, :2].max(axis=1)
    return model


class FrameRenderer:
    """Offscreen RGB frames of a model from one or more free cameras (``mujoco.Renderer``).

    Args:
        model: the env's ``MjModel``; the renderer draws a copy of it with the visual settings
            of ``view`` and ``scene`` (field of view, tessellation, floor), so physics is untouched.
        width, height: size of one view in pixels.
        view, scene, cameras: as in :class:`RenderSpec`.
    """

    def __init__(
        self,
        model,
        width: int,
        height: int,
        view: float = 1.0,
        scene: str = "fast",
        cameras: tuple[str, ...] = ("front",),
    ):
        import mujoco

        cameras = RenderSpec(max(width, height), view, scene, cameras).cameras  # validates
        self.model = _render_model(model, view, scene)
        self.renderer = mujoco.Renderer(self.model, height, width)
        if scene == "fast":
            flags = self.renderer.scene.flags
            for flag in ("mjRND_REFLECTION", "mjRND_SKYBOX", "mjRND_HAZE"):
                flags[getattr(mujoco.mjtRndFlag, flag)] = 0
        self.cameras = []
        for name in cameras:
            camera = mujoco.MjvCamera()
            camera.type = mujoco.mjtCamera.mjCAMERA_FREE
            camera.lookat[:] = CAMERAS[name]["lookat"]
            for key in ("distance", "elevation", "azimuth"):
                setattr(camera, key, CAMERAS[name][key])
            self.cameras.append(camera)
        self.frame = np.empty((height, width * len(cameras), 3), dtype=np.uint8)

    @property
    def camera(self):
        """The first view's ``MjvCamera``."""
        return self.cameras[0]

    def render(self, data) -> np.ndarray:
        """``MjData`` -> (height, width * len(cameras), 3) uint8 frame (a fresh array), the
        views side by side."""
        if len(self.cameras) == 1:
            self.renderer.update_scene(data, self.cameras[0])
            return self.renderer.render().copy()
        width = self.renderer.width
        for i, camera in enumerate(self.cameras):
            self.renderer.update_scene(data, camera)
            self.frame[:, i * width : (i + 1) * width] = self.renderer.render()
        return self.frame.copy()

    def close(self) -> None:
        self.renderer.close()


_RENDERERS: dict[tuple, FrameRenderer] = {}


def shared_renderer(
    model, width: int, height: int, view: float, scene: str, cameras: tuple[str, ...] = ("front",)
) -> FrameRenderer:
    """The process's :class:`FrameRenderer` for this size, view, scene and cameras, made on
    ``model`` the first time (it then renders any humanoid env's ``MjData``)."""
    key = (int(width), int(height), float(view), scene, check_cameras(cameras))
    if key not in _RENDERERS:
        _RENDERERS[key] = FrameRenderer(model, width, height, view, scene, cameras)
    return _RENDERERS[key]


@dataclass(frozen=True)
class HumanoidTask:
    """A target arm pose. ``arm_qpos``: (6,) radians for qpos[18:24]."""

    name: str
    arm_qpos: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.arm_qpos) != 6 or not all(np.isfinite(self.arm_qpos)):
            raise ValueError(f"task {self.name!r} needs 6 finite arm angles, got {self.arm_qpos}.")


def load_tasks(path: str | Path | None = None) -> dict[str, HumanoidTask]:
    """Tasks from a YAML file mapping a name to six angles in multiples of pi (``3/16``, ``-0.5``).

    The default is the package's ``humanoid_tasks.yaml`` (the paper's six tasks).
    """
    import yaml

    if path is None:
        text = (
            resources.files("seqreward.envs.humanoid")
            .joinpath("data/humanoid_tasks.yaml")
            .read_text()
        )
    else:
        text = Path(path).read_text()
    raw = yaml.safe_load(text) or {}
    tasks = {}
    for name, values in raw.items():
        if not isinstance(values, list):
            raise ValueError(f"task {name!r}: expected a list of 6 angles (multiples of pi).")
        angles = tuple(float(Fraction(str(v))) * np.pi for v in values)
        tasks[str(name)] = HumanoidTask(str(name), angles)
    return tasks


def get_task(name: str, path: str | Path | None = None) -> HumanoidTask:
    tasks = load_tasks(path)
    if name not in tasks:
        raise ValueError(f"unknown task {name!r}; valid tasks are {', '.join(tasks)}.")
    return tasks[name]


class HumanoidSequenceEnv(HumanoidEnv):
    """``Humanoid-v4`` for sequence following.

    Args:
        episode_length: steps per episode (120).
        render_mode: ``"rgb_array"`` or None; ``width``/``height`` set the frame size.
        fast_render: shadows and multisampling off (about 10x faster with software rendering).
        view, scene, cameras: the field of view, the scene and the views of a frame
            (:class:`RenderSpec`); ``width`` is one view's, a frame is ``width * len(cameras)``
            wide.
        reset_noise_scale: uniform noise on the initial qpos/qvel (v4's 1e-2).
        frame_in_info: put each step's rendered frame in ``info["frame"]`` (needs
            ``render_mode="rgb_array"``): what a visual reward sees.
    """

    def __init__(
        self,
        episode_length: int = 120,
        render_mode: str | None = None,
        width: int = 128,
        height: int = 128,
        fast_render: bool = True,
        reset_noise_scale: float = 1e-2,
        frame_in_info: bool = False,
        view: float = 1.0,
        scene: str = "fast",
        cameras: tuple[str, ...] = ("front",),
    ) -> None:
        import gymnasium as gym

        if int(episode_length) < 1:
            raise ValueError(f"episode_length must be >= 1, got {episode_length}.")
        if frame_in_info and render_mode != "rgb_array":
            raise ValueError('frame_in_info=True needs render_mode="rgb_array".')
        self.frame_in_info = frame_in_info
        cameras = RenderSpec(max(width, height), view, scene, cameras).cameras  # validates
        self.view, self.scene, self.cameras = float(view), scene, cameras
        self._frames: FrameRenderer | None = None
        super().__init__(
            terminate_when_unhealthy=False,
            reset_noise_scale=reset_noise_scale,
            render_mode=render_mode,
            width=width,
            height=height,
        )
        self.episode_length = int(episode_length)
        self.init_qpos = self.init_qpos.copy()
        self.init_qpos[2] = SPAWN_HEIGHT
        self.mujoco_renderer.default_cam_config = CAMERA
        if fast_render:
            self.model.vis.quality.shadowsize = 0
            self.model.vis.quality.offsamples = 0
        low = np.concatenate([self.observation_space.low, [0.0]])
        high = np.concatenate([self.observation_space.high, [1.0]])
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float64)
        self.t = 0

    def render(self):
        """(height, width * len(cameras), 3) uint8 frame with ``render_mode="rgb_array"``; other
        modes as gymnasium renders them. The envs of a process that render the same way share one
        :class:`FrameRenderer` (their models are the same XML): one GL context per env, switched
        on every frame, cost ~20% of the frame rate with eight envs."""
        if self.render_mode != "rgb_array":
            return super().render()
        if self._frames is None:
            self._frames = shared_renderer(
                self.model, self.width, self.height, self.view, self.scene, self.cameras
            )
        return self._frames.render(self.data)

    def close(self) -> None:
        self._frames = None  # the shared renderer lives as long as the process
        super().close()

    def geom_positions(self) -> np.ndarray:
        """(18, 3) geom positions relative to the torso geom."""
        xpos = self.data.geom_xpos
        return (xpos - xpos[TORSO_GEOM]).copy()

    def _get_obs(self) -> np.ndarray:
        return np.concatenate([super()._get_obs(), [self.t / self.episode_length]])

    def reset_model(self) -> np.ndarray:
        self.t = 0
        return super().reset_model()

    def _info(self) -> dict[str, Any]:
        info = {"geom_xpos": self.geom_positions(), "torso_height": float(self.data.qpos[2])}
        if self.frame_in_info:
            info["frame"] = self.render()
        return info

    def step(self, action: np.ndarray):
        self.do_simulation(action, self.frame_skip)
        self.t += 1
        z = float(self.data.qpos[2])
        stability = float(
            np.exp(-((z - SPAWN_HEIGHT) ** 2)) - 0.1 * np.sum(np.square(self.data.ctrl))
        )
        terminated = self.t >= self.episode_length
        return self._get_obs(), stability, terminated, False, self._info()

    def set_pose(self, qpos: np.ndarray) -> None:
        """Kinematic pose: set qpos with zero velocity and recompute positions (no simulation)."""
        self.set_state(np.asarray(qpos, dtype=np.float64), np.zeros(self.model.nv))


def demo_qpos(env: HumanoidSequenceEnv, task: HumanoidTask, n_frames: int = 10) -> np.ndarray:
    """(n_frames, nq) poses linearly interpolated from the initial pose to the task's target,
    fractions 1/n ... n/n of the way (the initial pose itself is not a frame)."""
    start = env.init_qpos.copy()
    target = start.copy()
    target[ARM_QPOS] = task.arm_qpos
    fractions = np.arange(1, n_frames + 1) / n_frames
    return start[None] + fractions[:, None] * (target - start)[None]


def make_demo(
    task: HumanoidTask, n_frames: int = 10, render: RenderSpec | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """Kinematic demonstration of ``task``, rendered as ``render`` says (None: not rendered).

    Returns:
        ``(geom_xpos, frames)``: (n_frames, 18, 3) torso-relative geom positions and, when
        rendered, (n_frames, size, size * len(cameras), 3) uint8 images.
    """
    options = render.env_kwargs() if render else {}
    env = HumanoidSequenceEnv(render_mode="rgb_array" if render else None, **options)
    env.reset(seed=0)
    geoms, images = [], []
    for qpos in demo_qpos(env, task, n_frames):
        env.set_pose(qpos)
        geoms.append(env.geom_positions())
        if render:
            images.append(env.render())
    env.close()
    return np.stack(geoms), (np.stack(images) if render else None)
