"""Humanoid sequence-following on MuJoCo ``Humanoid-v4`` (the paper's main experiment).

Differences from gymnasium's ``Humanoid-v4``, all from the paper and the authors' release:

* spawned upright with the torso at ``qpos[2] = 1.3`` (arms curled toward the chest), small reset
  noise as in v4;
* no termination when unhealthy; every episode lasts ``episode_length`` (120) steps of
  ``frame_skip`` 5 and then terminates (the normalised time step is the observation's last entry);
* reward: the stability reward ``exp(-(z - 1.3)^2) - 0.1 * sum(ctrl^2)``; the sequence reward is
  added at episode end from ``info["geom_xpos"]``;
* the release's camera (tracking the torso, distance 3.5, azimuth 180, elevation -10) and fast
  headless rendering (shadows and multisampling off).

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

ARM_QPOS = slice(18, 24)
SPAWN_HEIGHT = 1.3
CAMERA = {
    "trackbodyid": 1,
    "distance": 3.5,
    "lookat": np.array([0.25, 0.0, 1.25]),
    "elevation": -10.0,
    "azimuth": 180.0,
}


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
        text = resources.files("seqreward.envs").joinpath("data/humanoid_tasks.yaml").read_text()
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
    ) -> None:
        import gymnasium as gym

        if int(episode_length) < 1:
            raise ValueError(f"episode_length must be >= 1, got {episode_length}.")
        if frame_in_info and render_mode != "rgb_array":
            raise ValueError('frame_in_info=True needs render_mode="rgb_array".')
        self.frame_in_info = frame_in_info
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
    task: HumanoidTask, n_frames: int = 10, size: int = 128, render: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """Kinematic demonstration of ``task``.

    Returns:
        ``(geom_xpos, frames)``: (n_frames, 18, 3) torso-relative geom positions and, with
        ``render``, (n_frames, size, size, 3) uint8 images from the release's camera.
    """
    env = HumanoidSequenceEnv(render_mode="rgb_array" if render else None, width=size, height=size)
    env.reset(seed=0)
    geoms, images = [], []
    for qpos in demo_qpos(env, task, n_frames):
        env.set_pose(qpos)
        geoms.append(env.geom_positions())
        if render:
            images.append(env.render())
    env.close()
    return np.stack(geoms), (np.stack(images) if render else None)
