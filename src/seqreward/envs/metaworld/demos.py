"""Meta-World demonstrations: the scripted expert's rollouts and reference episodes, ORCA's
misalignments of them (``medium``: its hand-picked frames; ``fast`` / ``slow``: its random
warps) and the shipped demos (``seqreward demo metaworld``)."""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.envs.metaworld.env import (
    ACTION_REPEAT,
    MEDIUM_ELSEWHERE,
    MEDIUM_INDICES,
    STOP_AFTER_SUCCESS,
    TASKS,
    FrameRenderer,
    check_task,
    learner_frame,
    make_task_env,
    policy_episode,
    scripted_policy,
)
from seqreward.errors import UsageError
from seqreward.matching.misalign import misaligned_indices

EXPERT = "scripted expert"


def policy_name(hold_after: int | None = None, random_actions: bool = False) -> str:
    """The label of a reference policy (:func:`seqreward.envs.metaworld.env.policy_episode`)."""
    if random_actions:
        return "random actions"
    if hold_after is None:
        return EXPERT
    return "never moves" if hold_after == 0 else f"expert, holds after {hold_after}"


def reference_episodes(
    task: str,
    seeds: Sequence[int],
    holds: Sequence[int] = (0, 10, 20),
    learned: Mapping[str, Callable[[np.ndarray], np.ndarray]] | None = None,
    progress: bool = False,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The reference policies' episodes, one per placement seed: the scripted expert, the
    expert holding still after each of ``holds`` agent steps (0: never moves), random actions,
    and each ``learned`` policy (label -> (40,) observation -> (4,) action).

    Returns:
        Policy label (:func:`policy_name`) -> ``(frames (S, T, 9), success steps (S,))``.
    """
    from tqdm import tqdm

    if not seeds:
        raise ValueError("seeds must name at least one placement seed.")
    if any(k < 0 for k in holds):
        raise ValueError(f"holds must be agent steps >= 0, got {list(holds)}.")
    policies: dict[str, dict[str, Any]] = {policy_name(): {}}
    policies.update({policy_name(k): {"hold_after": k} for k in holds})
    policies[policy_name(random_actions=True)] = {"random_actions": True}
    for label, act in (learned or {}).items():
        policies[label] = {"act": act}
    found = {}
    bar = tqdm(total=len(policies) * len(seeds), desc="episodes", disable=not progress)
    for name, kwargs in policies.items():
        episodes = []
        for seed in seeds:
            if "act" in kwargs:
                episodes.append(policy_episode(task, seed, **kwargs))
            else:  # scripted, stopped and random episodes: one simulation per process
                episodes.append(_scripted_episode(task, seed, **kwargs))
            bar.update()
        frames = np.stack([f for f, _ in episodes])
        found[name] = (frames, np.array([steps for _, steps in episodes], dtype=float))
    bar.close()
    return found


@functools.lru_cache(maxsize=512)
def _scripted_episode(
    task: str, seed: int, hold_after: int | None = None, random_actions: bool = False
) -> tuple[np.ndarray, int]:
    """:func:`policy_episode` of a policy with no learned part, computed once per process
    (``audit metaworld`` scores the same episodes for its table and for its diagnosis); the
    frames are read-only, shared by every caller."""
    frames, steps = policy_episode(task, seed, hold_after, random_actions)
    frames.setflags(write=False)
    return frames, steps


def scripted_rollout(task: str, seed: int = 0, render_size: int | None = 128) -> dict[str, Any]:
    """One rollout of the scripted policy (actions clipped to [-1, 1]) at simulator steps.

    Returns:
        ``states`` (S, 39) after each simulator step, ``success`` (S,) bool, ``frames``
        (S, size, size, 3) uint8 renders (None without ``render_size``); S = the task's
        simulator steps.
    """
    task = check_task(task)
    sim_steps, camera = TASKS[task]
    env = make_task_env(task, seed)
    env.seed(seed)
    state, _ = env.reset()
    policy = scripted_policy(task)
    renderer = FrameRenderer(env.model, render_size, camera) if render_size else None
    states, success, frames = [], [], []
    done = False
    for _ in range(sim_steps):
        action = np.clip(policy.get_action(state), -1.0, 1.0)
        if done and task in STOP_AFTER_SUCCESS:
            action = np.zeros_like(action)
        state, _, _, _, info = env.step(action)
        states.append(np.asarray(state, dtype=np.float64))
        success.append(bool(info["success"]))
        done = done or success[-1]
        if renderer is not None:
            frames.append(renderer.render(env.data))
    if renderer is not None:
        renderer.close()
    env.close()
    return {
        "states": np.stack(states),
        "success": np.array(success),
        "frames": np.stack(frames) if frames else None,
    }


def demo_indices(
    task: str,
    length: int,
    misalign: str = "none",
    sections: int = 1,
    seed: int = 0,
    success: np.ndarray | None = None,
) -> list[int]:
    """Which frames of a ``length``-frame demonstration a (mis)aligned demo keeps, in order.

    Args:
        misalign: ``none`` (all frames), ``medium`` (ORCA's hand-picked indices; on a task
            outside ORCA's ten, which has none, ORCA's random ``fast`` warp of 3 sections with
            seed 0: :data:`MEDIUM_ELSEWHERE`), ``fast`` or
            ``slow`` (ORCA's random ablation: the demo cut once it has been successful for 10%
            of its length in a row, split in 5 sections, ``sections`` of them warped: fast keeps
            every k-th frame, k in {2, 4, 6, 8, 10}; slow repeats each frame 1-5 extra times;
            ``seed`` draws the sections and factors).
        success: (length,) the demo's success flags (``fast`` / ``slow``).
    """
    if misalign == "none":
        return list(range(length))
    if misalign == "medium" and check_task(task) not in MEDIUM_INDICES:
        # ORCA picked medium indices for its ten tasks only; elsewhere its random fast warp
        misalign, sections, seed = MEDIUM_ELSEWHERE
    if misalign == "medium":
        indices = MEDIUM_INDICES[check_task(task)]
        if max(indices) >= length:
            raise UsageError(f"the {task} demo has {length} frames; ORCA's indices need more.")
        return list(indices)
    if misalign not in ("fast", "slow"):
        raise UsageError(f"misalign must be none, medium, fast or slow, got {misalign!r}.")
    if not 1 <= sections <= 5:
        raise UsageError(f"sections must be 1-5 (of the demo's 5), got {sections}.")
    if success is None or len(success) != length:
        raise UsageError("fast / slow misalignment needs the demo's success flags.")
    run = max(1, int(np.ceil(0.1 * length)))
    end = length
    for start in range(length - run + 1):
        if np.all(success[start : start + run]):
            end = start + run
            break
    return misaligned_indices(length, misalign, sections, np.random.default_rng(seed), end)


@dataclass
class MetaWorldDemoConfig:
    """What ``seqreward demo metaworld`` writes.

    Attributes:
        task: one of :data:`TASKS` (``button-press``, ...).
        seed: the scripted rollout's placement seed.
        misalign: ``none`` (the aligned demo: every other simulator frame), ``medium`` (ORCA's
            hand-picked frames), ``fast`` or ``slow`` (ORCA's random misalignment).
        sections: sections of five warped by ``fast`` / ``slow`` (1, 3 or 5 in ORCA).
        misalign_seed: the random misalignment's seed.
        render_size: frame side of the GIF (0: no frames).
    """

    task: str = "button-press"
    seed: int = 0
    misalign: str = "none"
    sections: int = 1
    misalign_seed: int = 0
    render_size: int = 128

    def __post_init__(self) -> None:
        self.task = check_task(self.task)
        if self.misalign not in ("none", "medium", "fast", "slow"):
            raise UsageError(f"misalign must be none, medium, fast or slow, got {self.misalign!r}.")
        if not 1 <= self.sections <= 5:
            raise UsageError(f"sections must be 1-5, got {self.sections}.")
        if self.render_size < 0:
            raise UsageError(f"render_size must be >= 0, got {self.render_size}.")


def make_demo(config: MetaWorldDemoConfig) -> dict[str, Any]:
    """The demonstration of a config: ``states`` (M, 39), ``frames`` (M, 9) positions,
    ``images`` (M, size, size, 3) or None, ``indices`` into the aligned demo, ``success`` (M,)."""
    rollout = scripted_rollout(config.task, config.seed, config.render_size or None)
    keep = slice(0, None, ACTION_REPEAT)  # every other simulator frame: the agent's time scale
    states, success = rollout["states"][keep], rollout["success"][keep]
    images = rollout["frames"][keep] if rollout["frames"] is not None else None
    indices = demo_indices(
        config.task,
        len(states),
        config.misalign,
        config.sections,
        config.misalign_seed,
        success,
    )
    return {
        "states": states[indices],
        "frames": learner_frame(states[indices]),
        "images": images[indices] if images is not None else None,
        "indices": indices,
        "success": success[indices],
        "aligned_success": success,
    }


def write_demo(config: MetaWorldDemoConfig, out: str | Path) -> Path:
    """Write a demonstration directory: ``states.npy`` (M, 39), ``frames.npy`` (M, 9),
    ``success.npy`` (M,), ``demo.json`` (task, seeds, misalignment, indices into the aligned
    demo), ``demo.gif`` (with ``render_size``)."""
    from seqreward.io import atomic_write, write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    demo = make_demo(config)
    atomic_write(out / "states.npy", lambda tmp: np.save(tmp, demo["states"]))
    atomic_write(out / "frames.npy", lambda tmp: np.save(tmp, demo["frames"]))
    atomic_write(out / "success.npy", lambda tmp: np.save(tmp, demo["success"]))
    success = demo["aligned_success"]
    write_json(
        out / "demo.json",
        {
            "env": "metaworld",
            "task": config.task,
            "seed": config.seed,
            "misalign": config.misalign,
            "sections": config.sections,
            "misalign_seed": config.misalign_seed,
            "indices": demo["indices"],
            "frames": len(demo["indices"]),
            "aligned_frames": len(success),
            "first_success": int(np.argmax(success)) if success.any() else None,
            "frame_layout": "hand xyz, object 1 xyz, object 2 xyz (state [0:3], [4:7], [11:14])",
        },
    )
    if demo["images"] is not None:
        import imageio.v3 as iio

        images = list(demo["images"])
        atomic_write(out / "demo.gif", lambda tmp: iio.imwrite(tmp, images, duration=80, loop=0))
    return out


SHIPPED = "data/demos"
SHIPPED_SEED = 0


def shipped_demo_dir(task: str) -> Path:
    """The package's aligned demonstration of ``task`` (scripted policy, seed 0; written by
    ``seqreward demo metaworld --task TASK --render-size 64``)."""
    from importlib import resources

    return Path(
        str(resources.files("seqreward.envs.metaworld").joinpath(SHIPPED, check_task(task)))
    )


def aligned_demo(task: str, seed: int = SHIPPED_SEED) -> tuple[np.ndarray, np.ndarray]:
    """The aligned demonstration's ``states`` (M, 39) and ``success`` (M,): the shipped one for
    seed 0 (so runs do not depend on re-simulating it), else a new scripted rollout."""
    path = shipped_demo_dir(task)
    if seed == SHIPPED_SEED and (path / "states.npy").is_file():
        return np.load(path / "states.npy"), np.load(path / "success.npy")
    rollout = scripted_rollout(task, seed, render_size=None)
    keep = slice(0, None, ACTION_REPEAT)
    return rollout["states"][keep], rollout["success"][keep]


def load_demo(task_or_dir: str | Path) -> np.ndarray:
    """The (M, 9) frames of a demo directory written by :func:`write_demo`."""
    path = Path(task_or_dir)
    if not (path / "frames.npy").is_file():
        raise UsageError(
            f"{task_or_dir} is not a Meta-World demo directory (no frames.npy); write one with "
            "`seqreward demo metaworld --task TASK --out DIR`."
        )
    return np.load(path / "frames.npy")
