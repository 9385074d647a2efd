"""Meta-World (v3, ``metaworld`` 3.1.1) as ORCA's benchmark: episodes, demonstrations, misalignment.

Setting (ORCA's release, Huey et al. 2025): an episode is 125 simulator steps (lever-pull and
basketball: 175) at action repeat 2, so 63 (88) agent steps; the policy observes the 39-d state
with the normalised time step appended (40-d); object and goal placements are drawn anew every
episode. The demonstration is one rollout of Meta-World's scripted policy, every other frame
kept (63 / 88 frames); ORCA's "medium" misaligned demos are hand-picked frame indices of it.

The learner frame (what the sequence reward compares, ``info["frame"]``) is part of the
*state*, not the release's ResNet50 features of rendered images: the hand and the objects'
positions, the observation slices ``[0:3]`` (hand xyz), ``[4:7]`` (object 1 xyz) and
``[11:14]`` (object 2 xyz, zeros for one-object tasks): (9,) float64.

MuJoCo 4 compatibility: metaworld 3.1.1 builds no env under MuJoCo 4 (``reset_mocap_welds``
writes an 11-value weld row where MuJoCo 4 has 12) and its stick tasks zero the wrong velocity
entries at reset. :func:`apply_mujoco_fixes` (applied as soon as ``metaworld`` is imported in a
process that imported this module, or at this module's import when it already was, so that
``gym.make("Meta-World/MT1", ...)`` works beside it) writes the weld row at the running
MuJoCo's width (the new 12th value, "recompute the relative pose", stays 0) and zeroes the
thermos' own slide dofs. The scripted policies then succeed as under MuJoCo 3.3.0
(tested); trajectories differ from 3.3.0 by MuJoCo's own physics changes (3.7.0 added a
Coriolis term to weld constraints), so numbers are comparable in kind, not bit for bit.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import os
import sys
from collections.abc import Callable
from typing import Any, ClassVar

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must precede the mujoco import

import gymnasium as gym
import numpy as np

from seqreward.errors import UsageError

# The ten tasks of ORCA's Meta-World comparison: simulator steps per episode, and the camera
# its renders use (for our videos).
ORCA_TASKS: dict[str, tuple[int, str]] = {
    "button-press": (125, "corner"),
    "door-close": (125, "corner"),
    "door-open": (125, "corner3"),
    "window-open": (125, "corner3"),
    "lever-pull": (175, "corner3"),
    "hand-insert": (125, "corner3"),
    "push": (125, "corner3"),
    "basketball": (175, "corner"),
    "stick-push": (125, "corner"),
    "door-lock": (125, "corner"),
}
TASK_TABLE = "data/metaworld_tasks.csv"  # scripts/metaworld-episode-lengths.py writes it


def _task_table() -> list[dict[str, str]]:
    """The package's table of metaworld 3.1.1's fifty MT1 tasks: simulator steps (ORCA's for
    its ten, else 1.5 x the scripted policy's latest first success over five placements), the
    camera, and why a task has no length (its policy does not succeed)."""
    import csv
    from importlib import resources

    path = resources.files("seqreward.envs.metaworld").joinpath(TASK_TABLE)
    if not path.is_file():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


#: Every task a run can use: simulator steps per episode and camera.
TASKS: dict[str, tuple[int, str]] = {
    row["task"]: (int(row["sim_steps"]), row["camera"]) for row in _task_table() if row["sim_steps"]
}
TASKS.update(ORCA_TASKS)
#: MT1 tasks that cannot be used here, with the reason.
UNUSABLE: dict[str, str] = {r["task"]: r["source"] for r in _task_table() if not r["sim_steps"]}
ACTION_REPEAT = 2
# The misaligned demo of a task ORCA picked no indices for: (misalign, sections, seed).
MEDIUM_ELSEWHERE = ("fast", 3, 0)
# ORCA's "medium" misaligned demos: indices into the 63 / 88-frame demonstration.
MEDIUM_INDICES: dict[str, list[int]] = {
    "window-open": [*range(5), *range(26, 38), 49, 50, 51],
    "button-press": [*range(15), 31, 43, 44],
    "door-close": [*range(15), 31, 43, 44],
    "door-open": [*range(15), 31, 32, 55, 56],
    "stick-push": [*range(10, 25), 49, 50, 51],
    "push": [*range(10, 25), 49, 50, 51],
    "door-lock": [*range(20), 28, 29, 30, 61, 62],
    "lever-pull": [*range(5, 18), 31, 32, 55, 56, 60, 61],
    "hand-insert": [*range(5, 18), 21, 22, 31, 32, 55, 56],
    "basketball": [*range(7, 20), 25, 26, 31, 32, 55, 56],
}
# Tasks whose scripted policy keeps pushing past the goal: its demo holds still once successful.
STOP_AFTER_SUCCESS = ("lever-pull",)
FRAME_SLICES = (slice(0, 3), slice(4, 7), slice(11, 14))  # hand, object 1, object 2 positions
FRAME_SIZE = 9


def learner_frame(state: np.ndarray) -> np.ndarray:
    """The positions the reward compares: state (..., 39) -> frame (..., 9)."""
    state = np.asarray(state, dtype=np.float64)
    return np.concatenate([state[..., s] for s in FRAME_SLICES], axis=-1)


def check_task(task: str) -> str:
    """``task`` (``button-press``, or with its ``-v3`` suffix) as a key of :data:`TASKS`."""
    name = str(task).removesuffix("-v3")
    if name in UNUSABLE:
        raise UsageError(f"Meta-World task {name!r} cannot be used here: {UNUSABLE[name]}.")
    if name not in TASKS:
        import difflib

        near = difflib.get_close_matches(name, list(TASKS), n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise UsageError(
            f"unknown Meta-World task {task!r}{hint}; metaworld 3.1.1's MT1 tasks are "
            f"{', '.join(sorted(TASKS))}."
        )
    return name


def agent_steps(task: str) -> int:
    """Agent steps of an episode: ceil(simulator steps / action repeat) (63, or 88)."""
    return -(-TASKS[check_task(task)][0] // ACTION_REPEAT)


def _import_metaworld():
    try:
        import metaworld  # noqa: F401 - registers the envs
        from metaworld import policies
        from metaworld.env_dict import ALL_V3_ENVIRONMENTS_GOAL_OBSERVABLE
    except ImportError as error:
        raise UsageError(
            "Meta-World needs metaworld 3.1.1 beside MuJoCo 4: pip install 'seqreward[metaworld]' "
            "&& pip install --no-deps metaworld==3.1.1 (its own pin would downgrade MuJoCo)."
        ) from error
    apply_mujoco_fixes()
    return ALL_V3_ENVIRONMENTS_GOAL_OBSERVABLE, policies


_FIXED = False


def apply_mujoco_fixes() -> None:
    """Make metaworld 3.1.1 build and reset correctly under MuJoCo 4 (harmless under 3.x)."""
    global _FIXED
    if _FIXED:
        return
    import mujoco
    from metaworld.envs.sawyer_stick_pull_v3 import SawyerStickPullEnvV3
    from metaworld.envs.sawyer_stick_push_v3 import SawyerStickPushEnvV3
    from metaworld.sawyer_xyz_env import SawyerMocapBase

    # metaworld's weld: anchor 0, relative position 0, relative quaternion (-1, 0, 0, 0),
    # torque scale 5 (MuJoCo 3's 11 values); MuJoCo 4's 12th (recompute the pose) stays 0.
    weld = np.array([0, 0, 0, 0, 0, 0, -1, 0, 0, 0, 5], dtype=np.float64)

    def reset_mocap_welds(self) -> None:
        model = self.model
        if model.nmocap == 0:
            return
        row = np.zeros(model.eq_data.shape[1])
        row[: len(weld)] = weld
        for i in range(model.neq):
            if model.eq_type[i] == mujoco.mjtEq.mjEQ_WELD:
                model.eq_data[i] = row

    def set_thermos_xy(self, pos) -> None:  # zero the thermos' own slide dofs (15, 16)
        qpos, qvel = self.data.qpos.flat.copy(), self.data.qvel.flat.copy()
        for value, name in zip(pos, ("obj_slidex", "obj_slidey"), strict=False):
            joint = self.model.joint(name)
            qpos[joint.qposadr[0]] = value
            qvel[joint.dofadr[0]] = 0.0
        self.set_state(qpos, qvel)

    SawyerMocapBase.reset_mocap_welds = reset_mocap_welds
    SawyerStickPushEnvV3._set_obj_xyz = set_thermos_xy
    SawyerStickPullEnvV3._set_obj_xyz = set_thermos_xy
    _FIXED = True


class _FixesAfterImport(importlib.abc.MetaPathFinder):
    """Finds ``metaworld`` with the other finders and applies :func:`apply_mujoco_fixes` right
    after the package has run its ``__init__`` (then leaves ``sys.meta_path``)."""

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> Any:
        if name != "metaworld":
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.loader is not None:
            spec.loader = _FixingLoader(spec.loader)
        return spec


class _FixingLoader(importlib.abc.Loader):
    def __init__(self, inner: Any) -> None:
        self.inner = inner

    def create_module(self, spec: Any) -> Any:
        return self.inner.create_module(spec)

    def exec_module(self, module: Any) -> None:
        self.inner.exec_module(module)
        apply_mujoco_fixes()


def _fix_metaworld_when_imported() -> None:
    """:func:`apply_mujoco_fixes` now if ``metaworld`` is imported already, else the moment it
    is (importing metaworld costs seconds: a process that never uses it does not pay them)."""
    if "metaworld" in sys.modules:
        apply_mujoco_fixes()
    elif not any(isinstance(f, _FixesAfterImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _FixesAfterImport())


_fix_metaworld_when_imported()


def make_task_env(task: str, seed: int, checked: bool = True):
    """The raw v3 env of ``task`` (goal observable), placements drawn from its own RNG
    (``checked=False``: any MT1 name, for measuring the tasks' table)."""
    envs, _ = _import_metaworld()
    name = check_task(task) if checked else task
    env = envs[f"{name}-v3-goal-observable"](seed=seed)
    env._freeze_rand_vec = False  # a new placement every reset ...
    env.seeded_rand_vec = True  # ... from the env's own seeded RNG
    env.max_path_length = 10_000  # episodes end by this wrapper's count, not the env's
    return env


def scripted_policy(task: str, checked: bool = True):
    """Meta-World's scripted policy of ``task`` (``get_action(state) -> action``)."""
    _, policies = _import_metaworld()
    return policies.ENV_POLICY_MAP[f"{check_task(task) if checked else task}-v3"]()


class FrameRenderer:
    """Fast offscreen frames of a Meta-World model: shadows, reflections and multisampling off
    (~10x faster in software GL); the corner cameras are rolled 180 degrees in the model, so
    frames are turned upright."""

    def __init__(self, model, size: int = 128, camera: str = "corner") -> None:
        import mujoco

        model.vis.quality.shadowsize = 0
        model.vis.quality.offsamples = 0
        self.renderer = mujoco.Renderer(model, size, size)
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION):
            self.renderer.scene.flags[flag] = False
        self.camera = camera

    def render(self, data) -> np.ndarray:
        """(size, size, 3) uint8."""
        self.renderer.update_scene(data, camera=self.camera)
        return np.ascontiguousarray(self.renderer.render()[::-1, ::-1])

    def close(self) -> None:
        self.renderer.close()


class MetaWorldSequenceEnv(gym.Env):
    """One Meta-World task as ORCA's release runs it.

    Observation: (40,) float32, the 39-d state and the normalised time step. Action: (4,)
    in [-1, 1], repeated :data:`ACTION_REPEAT` simulator steps (the last agent step may run
    fewer, so an episode is exactly the task's simulator steps). Reward: Meta-World v3's
    dense reward of the task (0 .. 10 per simulator step), summed over the repeated steps as
    DrQ-v2's action repeat sums it; a run weighs it (``env_reward_weight``, 0 by default: the
    sequence reward alone; ``--reward env``: this reward alone). ``info``: ``frame`` (9,) positions
    (:func:`learner_frame`), ``state`` (39,), ``success`` (the task's success flag after the
    step's last simulator step). ``reset(seed=s)`` reseeds the placements.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 40}

    def __init__(
        self,
        task: str = "button-press",
        seed: int = 0,
        render_mode: str | None = None,
        render_size: int = 128,
    ) -> None:
        self.task = check_task(task)
        self.sim_steps, self.camera = TASKS[self.task]
        self.episode_length = agent_steps(self.task)
        self.env = make_task_env(self.task, seed)
        self.render_mode = render_mode
        self.render_size = render_size
        self._renderer = None
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (40,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._state = np.zeros(39)
        self._t = self._sim_t = 0

    def _observation(self) -> np.ndarray:
        time = self._t / self.episode_length
        return np.append(self._state, time).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: Any = None):
        super().reset(seed=seed)
        if seed is not None:
            self.env.seed(int(seed))
        state, _ = self.env.reset()
        self._state = np.asarray(state, dtype=np.float64)
        self._t = self._sim_t = 0
        return self._observation(), {"state": self._state.copy()}

    def step(self, action):
        if self._t >= self.episode_length:
            raise RuntimeError("the episode has ended; call reset()")
        action = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        info: dict[str, Any] = {}
        reward = 0.0
        for _ in range(min(ACTION_REPEAT, self.sim_steps - self._sim_t)):
            state, sim_reward, _, _, info = self.env.step(action)
            reward += float(sim_reward)
            self._sim_t += 1
        self._t += 1
        self._state = np.asarray(state, dtype=np.float64)
        done = self._t >= self.episode_length
        out = {
            "frame": learner_frame(self._state),
            "state": self._state.copy(),
            "success": bool(info.get("success", 0.0)),
        }
        return self._observation(), reward, done, False, out

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = FrameRenderer(self.env.model, self.render_size, self.camera)
        return self._renderer.render(self.env.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.env.close()


def policy_episode(
    task: str,
    seed: int,
    hold_after: int | None = None,
    random_actions: bool = False,
    act: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, int]:
    """One learner episode of a reference policy, for reward audits.

    The scripted policy acting every agent step (on the 39-d state; action repeat as the
    learner's), or with ``hold_after = k`` the same for k agent steps and then the zero action
    (the hand stays where it is: ``0`` never moves), or with ``random_actions`` uniform
    actions (seeded by ``seed``), or with ``act`` a learned policy: the learner's (40,)
    observation -> its (4,) action. ``seed`` draws the placements, as ``reset(seed=...)`` does.

    Returns:
        ``(frames (T, 9), success steps)``: the learner frames and the number of steps with
        ``info["success"]``.
    """
    if hold_after is not None and hold_after < 0:
        raise ValueError(f"hold_after must be >= 0 or None, got {hold_after}.")
    if sum((hold_after is not None, random_actions, act is not None)) > 1:
        raise ValueError("give at most one of hold_after, random_actions and act.")
    env = MetaWorldSequenceEnv(task, seed=seed)
    policy = scripted_policy(task)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    state, frames, successes = info["state"], [], 0
    for t in range(env.episode_length):
        if act is not None:
            action = np.asarray(act(obs), dtype=float)
        elif random_actions:
            action = rng.uniform(-1.0, 1.0, 4)
        elif hold_after is not None and t >= hold_after:
            action = np.zeros(4)
        else:
            action = np.clip(policy.get_action(state), -1.0, 1.0)
        obs, _, _, _, info = env.step(action)
        state = info["state"]
        frames.append(info["frame"])
        successes += info["success"]
    env.close()
    return np.stack(frames), int(successes)
