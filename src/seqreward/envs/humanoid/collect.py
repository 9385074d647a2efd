"""The humanoid play dataset: rendered frames with their privileged pose (``seqreward collect
humanoid``), in the format :mod:`seqreward.visual.dataset` reads.

A dataset directory holds compressed shards ``shard-00000.npz`` ... and ``manifest.json``.
Each shard is a deterministic function of ``(seed, shard index)``, so collection resumes after a
crash by skipping finished shards, and two machines given the same seed write identical data.
A shard holds ``rollouts_per_shard`` rollouts of 120 steps, of four kinds:

* ``pose``: kinematic and upright, the arms moving from the initial pose toward a target (one of
  the tasks, or a random pose within the joint ranges), with noise on every joint and a slight
  torso tilt: the demonstrations' distribution, and a standing learner's;
* ``reach``: simulated, a PD controller drives the arms toward a target with noisy torques on
  the other joints; the humanoid staggers and often falls;
* ``random``: simulated, temporally correlated random torques; it falls.
* ``posture``: kinematic like ``pose``, with the postures a learner visits before it falls:
  crouching, kneeling on one knee, leaning (hips, knees, abdomen and torso tilt ramping in with
  the arms), the body put down with its lowest point on the floor.

Frames are rendered as :class:`~seqreward.visual.rendering.RenderSpec` says (``size``, ``view``,
``scene``): the frames the encoder reads, rendered the way the learner's are.

Frames are kept as in the paper: one every ``k`` = 5 steps, and the first four of a rollout only
25% of the time (then a random frame of that 5-step interval). Splits: rollouts are ``train``,
``val`` or ``test``; test rollouts have random targets only (poses no training rollout saw);
every frame whose torso is below :data:`FALLEN_HEIGHT` is ``fallen`` whatever its rollout
(never trained on: the out-of-distribution set for the uncertainty).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.io import atomic_write, write_json
from seqreward.visual.dataset import SPLITS, sha256_of

KINDS = ("pose", "reach", "random", "posture")
FALLEN_HEIGHT = 0.9  # torso height (m) below which a frame counts as fallen
FORMAT_VERSION = 1


@dataclass(frozen=True)
class CollectConfig:
    """What defines a dataset; two collections with equal configs are identical.

    Attributes:
        samples: frames to collect (at least; whole shards are written).
        size: rendered image side in pixels.
        view, scene, cameras: the field of view, the scene and the views of a frame
            (``RenderSpec``). Rendering draws no random numbers, so two collections that differ
            only in these hold the same poses.
        seed: RNG seed.
        k: keep one frame every ``k`` steps.
        first_keep: probability of keeping each of a rollout's first four frames.
        episode_length: steps per rollout.
        rollouts_per_shard: rollouts in one shard file.
        kind_weights: probabilities of the ``pose``, ``reach``, ``random`` and ``posture``
            kinds (three weights: no ``posture`` rollouts).
        task_fraction: probability that a target is one of the tasks (else a random pose).
        val_fraction, test_fraction: fractions of rollouts held out.
    """

    samples: int = 9000
    size: int = 64
    view: float = 0.75
    scene: str = "fast"
    cameras: tuple[str, ...] = ("front", "top")
    seed: int = 0
    k: int = 5
    first_keep: float = 0.25
    episode_length: int = 120
    rollouts_per_shard: int = 16
    kind_weights: tuple[float, ...] = (0.5, 0.2, 0.1, 0.2)
    task_fraction: float = 0.4
    val_fraction: float = 0.1
    test_fraction: float = 0.1

    def __post_init__(self) -> None:
        for name in ("samples", "size", "k", "episode_length", "rollouts_per_shard"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}.")
        if self.size < 32:
            raise ValueError(f"size must be >= 32 pixels, got {self.size}.")
        if not 0.0 <= self.first_keep <= 1.0:
            raise ValueError(f"first_keep must be in [0, 1], got {self.first_keep}.")
        weights = self.kind_weights
        if len(weights) not in (3, 4) or min(weights) < 0 or sum(weights) <= 0:
            raise ValueError(
                f"kind_weights needs 3 or 4 non-negative weights (pose, reach, random[, posture]),"
                f" got {weights}."
            )
        object.__setattr__(self, "cameras", self.render_spec().cameras)  # validates, as a tuple

    def render_spec(self):
        """The :class:`~seqreward.visual.rendering.RenderSpec` of the dataset's frames."""
        from seqreward.visual.rendering import RenderSpec

        return RenderSpec(self.size, self.view, self.scene, self.cameras)
        if self.val_fraction + self.test_fraction >= 1.0:
            raise ValueError("val_fraction + test_fraction must be < 1.")


def kept_steps(rng: np.random.Generator, episode_length: int, k: int, first_keep: float) -> list:
    """Steps of one rollout whose frames are kept: ``[0, k, 2k, ...]``, each of the first four
    kept only with probability ``first_keep`` and then moved to a random step of its interval."""
    steps = []
    for i, start in enumerate(range(0, episode_length, k)):
        if i < 4:
            if rng.random() < first_keep:
                steps.append(int(rng.integers(start, min(start + k, episode_length))))
        else:
            steps.append(start)
    return steps


def _arm_bounds(env) -> tuple[np.ndarray, np.ndarray]:
    """Arm joint ranges, widened to include every task's target (some lie past the limits)."""
    from seqreward.envs.humanoid.env import load_tasks

    low, high = env.model.jnt_range[12:18].T.copy()  # joints 12-17 are the arms
    targets = np.array([t.arm_qpos for t in load_tasks().values()])
    return np.minimum(low, targets.min(0)), np.maximum(high, targets.max(0))


def _target(rng: np.random.Generator, env, config: CollectConfig, random_only: bool) -> np.ndarray:
    from seqreward.envs.humanoid.env import load_tasks

    if not random_only and rng.random() < config.task_fraction:
        tasks = list(load_tasks().values())
        base = np.array(tasks[rng.integers(len(tasks))].arm_qpos)
        return base + rng.normal(0.0, 0.1, 6)
    low, high = _arm_bounds(env)
    return rng.uniform(low, high)


def _tilt(rng: np.random.Generator, scale: float) -> np.ndarray:
    """A unit quaternion (w, x, y, z) close to upright."""
    q = np.concatenate([[1.0], rng.normal(0.0, scale, 3)])
    return q / np.linalg.norm(q)


def _pose_rollout(rng, env, config, target, steps) -> Iterator[tuple[int, np.ndarray]]:
    """Kinematic: ramp the arms toward ``target`` (then hold), the rest of the body jittering."""
    from seqreward.envs.humanoid.env import ARM_QPOS

    start = env.init_qpos.copy()
    ramp = int(rng.integers(5, config.episode_length))
    body_offset = rng.normal(0.0, 0.08, env.model.nq - 7)
    height = rng.uniform(1.2, 1.4)
    for t in steps:
        qpos = start.copy()
        fraction = min(1.0, (t + 1) / ramp)
        qpos[ARM_QPOS] = start[ARM_QPOS] + fraction * (target - start[ARM_QPOS])
        qpos[ARM_QPOS] += rng.normal(0.0, 0.05, 6)
        qpos[7:] += body_offset * fraction + rng.normal(0.0, 0.02, env.model.nq - 7)
        qpos[2] = height
        qpos[3:7] = _tilt(rng, 0.04)
        env.set_pose(qpos)
        yield t, qpos


LEG_QPOS = {"right_hip_y": 12, "right_knee": 13, "left_hip_y": 16, "left_knee": 17}
ABDOMEN_QPOS = slice(7, 10)  # abdomen z, y, x


def _posture(rng: np.random.Generator) -> dict[int, float]:
    """A random target posture: qpos index -> angle (radians), squatting, kneeling or leaning."""
    posture: dict[int, float] = {}
    style = rng.choice(["crouch", "kneel", "lean"])
    if style == "crouch":  # thighs forward by a, knees bent ~2a: feet stay under the hips
        a = rng.uniform(0.2, 1.2)
        for side in ("right", "left"):
            posture[LEG_QPOS[f"{side}_hip_y"]] = -a + rng.normal(0.0, 0.1)
            posture[LEG_QPOS[f"{side}_knee"]] = -min(2.6, 2 * a + rng.normal(0.0, 0.15))
    elif style == "kneel":  # one knee down (thigh vertical, shin back), the other leg forward
        down, up = ("right", "left") if rng.random() < 0.5 else ("left", "right")
        posture[LEG_QPOS[f"{down}_hip_y"]] = rng.normal(0.0, 0.15)
        posture[LEG_QPOS[f"{down}_knee"]] = -rng.uniform(1.3, 1.7)
        posture[LEG_QPOS[f"{up}_hip_y"]] = -rng.uniform(1.2, 1.6)
        posture[LEG_QPOS[f"{up}_knee"]] = -rng.uniform(1.3, 1.7)
    abdomen = (
        rng.normal(0.0, [0.2, 0.25, 0.15])
        if style != "lean"
        else [rng.normal(0.0, 0.3), rng.uniform(-0.9, 0.4), rng.uniform(-0.5, 0.5)]
    )
    for offset, angle in enumerate(abdomen):
        posture[ABDOMEN_QPOS.start + offset] = float(angle)
    return posture


def _put_on_floor(env, clearance: float) -> None:
    """Move the root vertically so that the body's lowest point is ``clearance`` above z = 0
    (capsule ends and spheres, from the geoms' centres, axes and sizes; geom 0 is the floor)."""
    import mujoco

    model, data = env.model, env.data
    geoms = np.arange(1, model.ngeom)
    z = data.geom_xpos[geoms, 2]
    radius = model.geom_size[geoms, 0]
    capsule = model.geom_type[geoms] == mujoco.mjtGeom.mjGEOM_CAPSULE
    axis_z = np.abs(data.geom_xmat[geoms].reshape(-1, 3, 3)[:, 2, 2])  # z of the local z axis
    half = np.where(capsule, model.geom_size[geoms, 1] * axis_z, 0.0)
    lowest = float((z - half - radius).min())
    qpos = data.qpos.copy()
    qpos[2] += clearance - lowest
    env.set_pose(qpos)


def _posture_rollout(rng, env, config, target, steps) -> Iterator[tuple[int, np.ndarray]]:
    """Kinematic: arms toward ``target`` while a crouch, kneel or lean ramps in; on the floor."""
    from seqreward.envs.humanoid.env import ARM_QPOS

    start = env.init_qpos.copy()
    ramp = int(rng.integers(5, config.episode_length))
    posture = _posture(rng)
    tilt = rng.normal(0.0, 0.12, 3)  # torso tilt (axis-angle-like), ramped in with the posture
    for t in steps:
        qpos = start.copy()
        fraction = min(1.0, (t + 1) / ramp)
        qpos[ARM_QPOS] = start[ARM_QPOS] + fraction * (target - start[ARM_QPOS])
        qpos[ARM_QPOS] += rng.normal(0.0, 0.05, 6)
        for index, angle in posture.items():
            qpos[index] = start[index] + fraction * (angle - start[index])
        qpos[7:] += rng.normal(0.0, 0.02, env.model.nq - 7)
        q = np.concatenate([[1.0], fraction * tilt + rng.normal(0.0, 0.02, 3)])
        qpos[3:7] = q / np.linalg.norm(q)
        env.set_pose(qpos)
        _put_on_floor(env, rng.uniform(0.0, 0.02))
        yield t, env.data.qpos.copy()


def _simulated_rollout(rng, env, config, target, steps, kind) -> Iterator[tuple[int, np.ndarray]]:
    """Simulated: PD on the arms toward ``target`` (``reach``) or correlated random torques."""
    import mujoco

    keep = set(steps)
    noise = np.zeros(env.model.nu)
    low, high = env.action_space.low, env.action_space.high
    for t in range(config.episode_length):
        noise = 0.8 * noise + rng.normal(0.0, 0.15, env.model.nu)
        if kind == "reach":
            q, qd = env.data.qpos[18:24], env.data.qvel[17:23]
            action = noise.copy()
            action[11:] = 2.0 * (target - q) - 0.2 * qd + 0.3 * noise[11:]
        else:
            action = 2.5 * noise
        env.step(np.clip(action, low, high))
        if t in keep:
            # after mj_step, positions lag qpos by one integration: recompute them, so that the
            # frame, the geom positions and the stored qpos are one state
            mujoco.mj_forward(env.model, env.data)
            yield t, env.data.qpos.copy()


def collect_shard(config: CollectConfig, index: int, quiet: bool = True) -> dict[str, np.ndarray]:
    """Render shard ``index`` of the dataset: a dict of arrays, one row per kept frame.

    Returns:
        ``images`` (N, size, size * len(cameras), 3) uint8, ``geom_xpos`` (N, 18, 3) float32
        (torso-relative),
        ``qpos`` (N, 24) float32, ``torso_height`` (N,) float32, ``rollout`` (N,) int32,
        ``step`` (N,) int16, ``kind`` (N,) int8 (index into :data:`KINDS`), ``split`` (N,) int8
        (index into :data:`SPLITS`).
    """
    from seqreward.envs.humanoid.env import HumanoidSequenceEnv

    env = HumanoidSequenceEnv(
        config.episode_length, render_mode="rgb_array", **config.render_spec().env_kwargs()
    )
    rows: dict[str, list] = {
        k: [] for k in ("images", "geom_xpos", "qpos", "torso_height", "rollout", "step")
    }
    rows.update(kind=[], split=[])
    for r in range(config.rollouts_per_shard):
        rollout = index * config.rollouts_per_shard + r
        rng = np.random.default_rng([config.seed, rollout])
        u = rng.random()
        split = (
            2
            if u < config.test_fraction
            else 1
            if u < config.test_fraction + config.val_fraction
            else 0
        )
        weights = np.asarray(config.kind_weights) / sum(config.kind_weights)
        kind = KINDS[rng.choice(len(weights), p=weights)]
        env.reset(seed=int(rng.integers(2**31)))
        target = _target(rng, env, config, random_only=split == 2)
        steps = kept_steps(rng, config.episode_length, config.k, config.first_keep)
        if kind == "pose":
            frames = _pose_rollout(rng, env, config, target, steps)
        elif kind == "posture":
            frames = _posture_rollout(rng, env, config, target, steps)
        else:
            frames = _simulated_rollout(rng, env, config, target, steps, kind)
        for t, qpos in frames:
            height = float(qpos[2])
            rows["images"].append(env.render())
            rows["geom_xpos"].append(env.geom_positions().astype(np.float32))
            rows["qpos"].append(qpos.astype(np.float32))
            rows["torso_height"].append(height)
            rows["rollout"].append(rollout)
            rows["step"].append(t)
            rows["kind"].append(KINDS.index(kind))
            rows["split"].append(3 if height < FALLEN_HEIGHT else split)
    env.close()
    dtypes = {
        "images": np.uint8,
        "geom_xpos": np.float32,
        "qpos": np.float32,
        "torso_height": np.float32,
        "rollout": np.int32,
        "step": np.int16,
        "kind": np.int8,
        "split": np.int8,
    }
    return {k: np.asarray(v, dtype=dtypes[k]) for k, v in rows.items()}


def _config_dict(config: CollectConfig) -> dict[str, Any]:
    d = asdict(config)
    d["kind_weights"] = list(config.kind_weights)
    d["cameras"] = list(config.cameras)
    return d


def _write_shard(args: tuple[CollectConfig, int, str]) -> dict[str, Any]:
    config, index, out = args
    shard = collect_shard(config, index)
    path = Path(out) / f"shard-{index:05d}.npz"
    atomic_write(path, lambda tmp: np.savez_compressed(tmp, **shard))
    counts = {name: int((shard["split"] == i).sum()) for i, name in enumerate(SPLITS)}
    return {
        "index": index,
        "file": path.name,
        "samples": len(shard["split"]),
        "splits": counts,
        "sha256": sha256_of(path),
    }


def collect(
    config: CollectConfig, out: str | Path, workers: int = 1, progress: bool = True
) -> dict[str, Any]:
    """Write (or finish) the dataset in ``out``; returns the manifest.

    Finished shards listed in an existing manifest with the same config are kept; a different
    config in ``out`` is an error rather than a silent mix of two datasets.
    """
    import multiprocessing as mp

    from tqdm.auto import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    manifest_path = out / "manifest.json"
    shards: list[dict[str, Any]] = []
    if manifest_path.is_file():
        old = json.loads(manifest_path.read_text())
        # datasets collected before frames could hold several views recorded no cameras
        if {"cameras": ["front"], **old.get("config", {})} != _config_dict(config):
            raise UsageError(
                f"{out} holds a dataset with a different config ({old.get('config')}); "
                "choose another --out or delete it."
            )
        shards = [s for s in old["shards"] if (out / s["file"]).is_file()]

    def manifest(complete: bool) -> dict[str, Any]:
        # incomplete: every shard written so far (gaps included), so a resume recomputes nothing
        shards = sorted(done.values(), key=lambda s: s["index"]) if not complete else kept
        splits = {name: sum(s["splits"][name] for s in shards) for name in SPLITS}
        return {
            "format": FORMAT_VERSION,
            "config": _config_dict(config),
            "complete": complete,
            "samples": sum(s["samples"] for s in shards),
            "splits": splits,
            "kinds": list(KINDS),
            "split_names": list(SPLITS),
            "shards": shards,
        }

    done = {s["index"]: s for s in shards}
    bar = tqdm(total=config.samples, disable=not progress, desc="collect", unit="frame")
    kept: list[dict[str, Any]] = []
    total, index = 0, 0
    context = mp.get_context("spawn")
    pool = context.Pool(workers) if workers > 1 else None
    try:
        while total < config.samples:
            # the first `workers` missing shard indices from `index` on, computed together
            todo, look = [], index
            while len(todo) < max(1, workers) and look < index + 10_000:
                if look not in done:
                    todo.append(look)
                look += 1
            batch = [(config, i, str(out)) for i in todo]
            results = pool.map(_write_shard, batch) if pool else [_write_shard(b) for b in batch]
            for result in results:
                done[result["index"]] = result
            while index in done and total < config.samples:
                kept.append(done[index])
                total += done[index]["samples"]
                bar.update(min(done[index]["samples"], config.samples - bar.n))
                index += 1
            write_json(manifest_path, manifest(complete=False))
    finally:
        if pool:
            pool.close()
            pool.join()
        bar.close()
    final = manifest(complete=True)
    write_json(manifest_path, final)
    return final
