"""Does the visual reward rank steps like the state reward? (``seqreward encoder fidelity``)

Fresh rollouts (a seed the dataset never used; every step rendered) are scored against each
task's demonstration twice: SDTW+ on the privileged geom positions (the truth) and SDTW+ on the
visual encodings of the rendered frames (with eq. 5's uncertainty scaling, with the release's
confidence weighting after matching, and with neither). Per rollout and task, the Spearman
correlation between the two per-step reward sequences measures fidelity. Writes
``fidelity.csv`` (one row per rollout x task), ``fidelity.json`` (medians and means) and
``fidelity.png`` (reward curves of a standing and a falling rollout, the paper's Figs. 5 and 11).
"""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from seqreward.errors import UsageError
from seqreward.io import save_figure, write_csv, write_json


def heldout_rollouts(n_rollouts: int, render, seed: int = 10_000) -> dict[str, np.ndarray]:
    """(R, T, ...) arrays of ``n_rollouts`` play rollouts with every step rendered as ``render``
    (a :class:`~seqreward.visual.rendering.RenderSpec`) says.

    Returns ``images`` (R, 120, size, size * views, 3), ``geom_xpos`` (R, 120, 18, 3),
    ``torso_height`` (R, 120) and ``kind`` (R,).
    """
    from seqreward.envs.humanoid.collect import CollectConfig, collect_shard

    config = CollectConfig(
        samples=1,
        size=render.size,
        view=render.view,
        scene=render.scene,
        cameras=render.cameras,
        seed=seed,
        k=1,
        first_keep=1.0,
        rollouts_per_shard=n_rollouts,
        val_fraction=0.0,
        test_fraction=0.0,
    )
    shard = collect_shard(config, 0)
    steps = config.episode_length
    return {
        "images": shard["images"].reshape(n_rollouts, steps, *shard["images"].shape[1:]),
        "geom_xpos": shard["geom_xpos"].reshape(n_rollouts, steps, 18, 3),
        "torso_height": shard["torso_height"].reshape(n_rollouts, steps),
        "kind": shard["kind"].reshape(n_rollouts, steps)[:, 0],
    }


#: Parts of the encoder's position error that ``reward_fidelity(oracle=...)`` can take away.
ORACLES = ("depth", "image-plane")


def without_error_part(encodings: np.ndarray, true_geoms: np.ndarray, part: str) -> np.ndarray:
    """(..., 55) encodings whose predicted positions lose one part of their error: ``depth``
    (along the camera's line of sight) or ``image-plane`` (across it); the rest stays.

    Args:
        encodings: (..., 55) encoder outputs (18x3 positions, then u(z)).
        true_geoms: (..., 18, 3) the frames' true torso-relative geom positions.
    """
    from seqreward.distance.visual import split_encoding
    from seqreward.visual.rendering import camera_forward
    from seqreward.visual.train import depth_and_image_plane_error

    if part not in ORACLES:
        raise UsageError(f"unknown oracle {part!r}; valid ones are {', '.join(ORACLES)}.")
    joints, u = split_encoding(encodings)
    depth, image_plane = depth_and_image_plane_error(joints, true_geoms, camera_forward())
    joints = joints - (depth if part == "depth" else image_plane)
    flat = joints.reshape(*joints.shape[:-2], -1)
    return np.concatenate([flat, u[..., None]], axis=-1).astype(np.float32)


def reward_fidelity(
    encoder,
    out: str | Path,
    tasks: list[str] | None = None,
    n_rollouts: int = 24,
    methods: tuple[str, ...] = ("sdtw+", "sdtw"),
    seed: int = 10_000,
    oracle: str | None = None,
) -> dict[str, Any]:
    """Spearman correlations between visual and state rewards; writes the CSV, JSON and figure.

    ``oracle`` (``depth`` or ``image-plane``) takes that part of the error out of the encoder's
    predictions, learner's and demo's (:func:`without_error_part`): the fidelity an encoder
    without it would give, which says where accuracy would pay.
    """
    from scipy.stats import spearmanr

    from seqreward.distance import ARM_GEOMS, encoding_confidence, pose_distance, visual_distance
    from seqreward.distance.visual import split_encoding
    from seqreward.envs.humanoid.collect import FALLEN_HEIGHT, KINDS
    from seqreward.envs.humanoid.demos import load_demo_frames, load_demo_geoms
    from seqreward.envs.humanoid.env import load_tasks
    from seqreward.envs.humanoid.run import HumanoidConfig, reward_options
    from seqreward.integration import SequenceReward

    tasks = tasks or list(load_tasks())
    if n_rollouts < 1:
        raise UsageError(f"n_rollouts (--rollouts) must be >= 1, got {n_rollouts}.")
    for task in tasks:  # the user's tasks, checked before anything renders
        try:
            load_demo_geoms(task)
        except ValueError as error:
            raise UsageError(f"--tasks {task}: {error}") from error
    if oracle is not None and oracle not in ORACLES:
        raise UsageError(f"unknown --oracle {oracle!r}; valid ones are {', '.join(ORACLES)}.")
    data = heldout_rollouts(n_rollouts, encoder.spec.render_spec(), seed)
    learner = encoder.encode(data["images"])
    if oracle:
        learner = without_error_part(learner, data["geom_xpos"], oracle)
    joints, uncertainty = split_encoding(learner)
    rows, curves = [], {}
    arm_error = 100 * np.linalg.norm(
        joints[:, :, ARM_GEOMS] - data["geom_xpos"][:, :, ARM_GEOMS], axis=-1
    ).mean(axis=(1, 2))
    unscaled = partial(visual_distance, scale=False)
    for task in tasks:
        demo_enc = encoder.encode(load_demo_frames(task, encoder.spec.render_spec()))
        demo_geoms = load_demo_geoms(task)
        if oracle:
            demo_enc = without_error_part(demo_enc, demo_geoms, oracle)
        task_rows = [
            {
                "task": task,
                "rollout": r,
                "kind": KINDS[int(data["kind"][r])],
                "fell": bool(data["torso_height"][r].min() < FALLEN_HEIGHT),
                "arm_error_cm": round(float(arm_error[r]), 2),
                "mean_uncertainty": round(float(uncertainty[r].mean()), 4),
            }
            for r in range(n_rollouts)
        ]
        for method in methods:
            options = reward_options(HumanoidConfig(reward=method))  # the training runs' options
            truth = SequenceReward(demo_geoms, pose_distance, method, **options)(data["geom_xpos"])
            visual = {
                "distance": SequenceReward(demo_enc, visual_distance, method, **options),
                "reward": SequenceReward(
                    demo_enc, unscaled, method, step_weight=encoding_confidence, **options
                ),
                "none": SequenceReward(demo_enc, unscaled, method, **options),
            }
            visual = {name: reward(learner) for name, reward in visual.items()}
            if method == methods[0]:
                curves[task] = (truth, visual)
            for r, row in enumerate(task_rows):
                for name, rewards in visual.items():
                    rho = spearmanr(truth[r], rewards[r]).statistic
                    row[f"spearman_{method}_{name}"] = (
                        round(float(rho), 4) if np.isfinite(rho) else ""
                    )
        rows += task_rows
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "fidelity.csv", rows, list(rows[0]))
    summary: dict[str, Any] = {
        "methods": list(methods),
        "rollouts": n_rollouts,
        "tasks": tasks,
        "oracle": oracle,
    }
    for key in [k for k in rows[0] if k.startswith("spearman_")]:
        for subset, keep in (("all", None), ("standing", False), ("fell", True)):
            values = [r[key] for r in rows if r[key] != "" and (keep is None or r["fell"] == keep)]
            if values:
                summary[f"{key}_{subset}_median"] = round(float(np.median(values)), 4)
                summary[f"{key}_{subset}_mean"] = round(float(np.mean(values)), 4)
    write_json(out / "fidelity.json", summary)
    _plot(out / "fidelity.png", data, learner, curves, tasks[0])
    return summary


def _plot(path: Path, data, learner, curves, task: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seqreward.envs.humanoid.collect import FALLEN_HEIGHT

    fell = data["torso_height"].min(axis=1) < FALLEN_HEIGHT
    picks = [("standing", int(np.argmin(fell))), ("falling", int(np.argmax(fell)))]
    state, visual = curves[task]
    fig, axes = plt.subplots(3, 2, figsize=(11, 7.5), gridspec_kw={"height_ratios": [1, 2, 1]})
    for col, (label, r) in enumerate(picks):
        strip = np.concatenate(list(data["images"][r, ::15]), axis=1)
        axes[0, col].imshow(strip)
        axes[0, col].set_axis_off()
        axes[0, col].set_title(f"{label} rollout {r} (every 15th frame) vs {task}")
        ax = axes[1, col]
        ax.plot(state[r], color="black", lw=2, label="state distance (truth)")
        ax.plot(visual["none"][r], label="visual, no uncertainty")
        ax.plot(visual["distance"][r], label="visual, eq. 5 (scaled distance)")
        ax.plot(visual["reward"][r], label="visual, confidence x reward")
        ax.set_ylabel("SDTW+ reward per step")
        ax.legend(fontsize=7)
        ax2 = axes[2, col]
        ax2.plot(learner[r, :, 54], color="tab:red", label="uncertainty u(z)")
        ax2.plot(data["torso_height"][r], color="tab:gray", label="torso height (m)")
        ax2.set_xlabel("step")
        ax2.legend(fontsize=7)
    fig.tight_layout()
    save_figure(path, fig, dpi=110)
    plt.close(fig)
