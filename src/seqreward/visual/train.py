"""Train and evaluate the visual encoder: ``seqreward encoder train`` / ``encoder eval``.

Training follows the paper's Appendix B.2: the joint predictor (backbone + head) regresses the
18 torso-relative geom positions with SGD (lr 0.008, momentum 0.875, batch 16); then the backbone
is frozen and the autoencoder is trained on its features with the same optimiser; finally the
offline mean and standard deviation of the reconstruction loss on the training frames are stored
for eq. (4). The model with the lowest validation error is kept. Options beyond the paper:
random shifts of the input (``shift``, DrQ-style: replicate-pad, then crop back at a random
offset) and a loss weighted toward the arm geoms (``arm_weight``), the only geoms the reward
reads. The output directory holds the model (``model.pt``, ``encoder.json``), ``metrics.csv``
(one row per epoch), ``tb/`` and ``checkpoint.pt`` (written atomically every epoch; a rerun
with the same arguments resumes).
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from seqreward.distance.pose import ARM_GEOMS
from seqreward.distance.visual import split_encoding
from seqreward.errors import UsageError
from seqreward.evaluation.statistics import bootstrap_mean_ci
from seqreward.io import atomic_write, write_csv, write_json
from seqreward.visual.backbones import load_pretrained
from seqreward.visual.dataset import load_dataset
from seqreward.visual.encoder import JointPredictor, VisualEncoder
from seqreward.visual.specs import EncoderTrainConfig


def _preprocessed(model: JointPredictor, images: np.ndarray, chunk: int = 512) -> torch.Tensor:
    """uint8 (N, H, V * W, 3) -> network inputs (N, 3 V, S, S), computed once (preprocessing is
    fixed)."""
    with torch.inference_mode():
        parts = [
            model.preprocess(torch.from_numpy(images[i : i + chunk]))
            for i in range(0, len(images), chunk)
        ]
    return torch.cat(parts)


def random_shift(x: torch.Tensor, pad: int, generator: torch.Generator | None = None):
    """(N, C, S, S) -> (N, C, S, S): each image replicate-padded by ``pad`` pixels and cropped
    back to S x S at a random integer offset (0 .. 2 pad in each direction)."""
    if pad == 0:
        return x
    side = x.shape[-1]
    padded = nn.functional.pad(x, (pad, pad, pad, pad), mode="replicate")
    offsets = torch.randint(0, 2 * pad + 1, (len(x), 2), generator=generator)
    return torch.stack(
        [
            padded[i, :, dy : dy + side, dx : dx + side]
            for i, (dy, dx) in enumerate(offsets.tolist())
        ]
    )


def output_weights(arm_weight: float) -> torch.Tensor:
    """(54,) weights of the flattened geom outputs: ``arm_weight`` on geoms 12-17, 1 elsewhere,
    scaled to mean 1 (so ``arm_weight`` 1 is the plain mean squared error)."""
    from seqreward.distance.visual import N_GEOMS

    w = torch.ones(N_GEOMS, 3)
    w[ARM_GEOMS] = float(arm_weight)
    w = w.reshape(-1)
    return w / w.mean()


def dataset_render(data: str | Path) -> dict[str, Any]:
    """``view``, ``scene`` and ``cameras`` of a dataset's frames, from its manifest (datasets
    collected before they were recorded: full view, reflective scene, the front camera)."""
    config = json.loads((Path(data) / "manifest.json").read_text())["config"]
    return {
        "view": float(config.get("view", 1.0)),
        "scene": config.get("scene", "reflective"),
        "cameras": tuple(config.get("cameras", ["front"])),
    }


def geom_error_cm(pred: np.ndarray, true: np.ndarray, geoms: slice = slice(None)) -> float:
    """Mean over frames and geoms of the Euclidean position error, in centimetres.

    Args:
        pred, true: (N, 18, 3) geom positions in metres.
    """
    return float(100.0 * np.linalg.norm(pred[:, geoms] - true[:, geoms], axis=-1).mean())


def depth_and_image_plane_error(
    pred: np.ndarray, true: np.ndarray, forward: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The position error ``e = pred - true`` split along the camera's viewing direction ``f``:
    ``(e . f) f`` (depth) and ``e - (e . f) f`` (the image plane); the two sum to ``e``.

    Args:
        pred, true: (..., 3) positions in metres.
        forward: (3,) unit viewing direction (:func:`seqreward.visual.rendering.camera_forward`).

    Returns:
        Two (..., 3) arrays.
    """
    error = np.asarray(pred) - np.asarray(true)
    depth = (error @ forward)[..., None] * forward
    return depth, error - depth


def depth_and_image_plane_error_cm(
    pred: np.ndarray, true: np.ndarray, forward: np.ndarray, geoms: slice = slice(None)
) -> tuple[float, float]:
    """Mean over frames and geoms of the depth and of the image-plane error norms
    (:func:`depth_and_image_plane_error`), in centimetres.

    Args:
        pred, true: (N, 18, 3) geom positions in metres.
        forward: (3,) unit viewing direction.
    """
    depth, image_plane = depth_and_image_plane_error(pred[:, geoms], true[:, geoms], forward)
    return (
        float(100.0 * np.linalg.norm(depth, axis=-1).mean()),
        float(100.0 * np.linalg.norm(image_plane, axis=-1).mean()),
    )


def _predict(
    model: JointPredictor, x: torch.Tensor, batch: int = 512
) -> tuple[np.ndarray, np.ndarray]:
    model.eval()
    joints, losses = [], []
    with torch.inference_mode():
        for i in range(0, len(x), batch):
            j, loss = model.predict(x[i : i + batch])
            joints.append(j.numpy())
            losses.append(loss.numpy())
    return np.concatenate(joints), np.concatenate(losses)


class EncoderTraining:
    """One resumable training run into ``out``."""

    def __init__(self, config: EncoderTrainConfig, out: str | Path, progress: bool = True) -> None:
        self.config = config
        self.out = Path(out)
        self.progress = progress

    def run(self) -> dict[str, Any]:
        from torch.utils.tensorboard import SummaryWriter
        from tqdm.auto import tqdm

        c = self.config
        torch.set_num_threads(c.threads)
        torch.manual_seed(c.seed)
        self.out.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        train = load_dataset(c.data, ("train",))
        val = load_dataset(c.data, ("val",))
        if len(train["images"]) < c.batch_size or not len(val["images"]):
            raise UsageError(f"{c.data} has too few train/val frames; collect more --samples.")
        spec = c.spec()
        spec.frame_size = int(train["images"].shape[1])
        for key, value in dataset_render(c.data).items():
            setattr(spec, key, value)
        model = JointPredictor(spec)
        if c.pretrained:
            load_pretrained(model.backbone, c.pretrained)
        y_train = torch.from_numpy(train["geom_xpos"].reshape(len(train["geom_xpos"]), -1))
        model.target_mean.copy_(y_train.mean(0))
        model.target_std.copy_(y_train.std(0).clamp_min(1e-3))
        x_train = _preprocessed(model, train["images"])
        x_val = _preprocessed(model, val["images"])

        optimizer = torch.optim.SGD(
            list(model.backbone.parameters()) + list(model.head.parameters()),
            lr=c.learning_rate,
            momentum=c.momentum,
        )
        ae_optimizer = torch.optim.SGD(
            model.autoencoder.parameters(), lr=c.learning_rate, momentum=c.momentum
        )
        self.weights = output_weights(c.arm_weight)
        self.features: torch.Tensor | None = None  # frozen-backbone features (autoencoder stage)
        rows: list[dict[str, Any]] = []
        best = {"val_error_cm": float("inf"), "state": None, "epoch": 0}
        start_epoch, elapsed_before = 0, 0.0
        checkpoint = self.out / "checkpoint.pt"
        config_dict = dataclasses.asdict(c)
        if checkpoint.is_file():
            state = torch.load(checkpoint, map_location="cpu", weights_only=False)
            if state["config"] != config_dict:
                raise ValueError(
                    f"{self.out} holds a run with another config; choose another --out."
                )
            model.load_state_dict(state["model"])
            optimizer.load_state_dict(state["optimizer"])
            ae_optimizer.load_state_dict(state["ae_optimizer"])
            rows, best, start_epoch = state["rows"], state["best"], state["epoch"]
            elapsed_before = state["elapsed"]
            torch.set_rng_state(state["rng"])

        writer = SummaryWriter(str(self.out / "tb"))
        total_epochs = c.epochs + c.ae_epochs
        bar = tqdm(
            range(start_epoch, total_epochs),
            initial=start_epoch,
            total=total_epochs,
            disable=not self.progress,
            desc=f"encoder {c.backbone}",
            unit="epoch",
        )
        for epoch in bar:
            stage = "joints" if epoch < c.epochs else "autoencoder"
            if stage == "autoencoder" and epoch == c.epochs and best["state"] is not None:
                model.load_state_dict(best["state"])  # the autoencoder sits on the best backbone
            train_loss = self._epoch(model, x_train, y_train, stage, optimizer, ae_optimizer)
            pred, recon = _predict(model, x_val)
            val_error = geom_error_cm(pred, val["geom_xpos"])
            row = {
                "epoch": epoch + 1,
                "stage": stage,
                "train_loss": round(train_loss, 6),
                "val_error_cm": round(val_error, 3),
                "val_arm_error_cm": round(geom_error_cm(pred, val["geom_xpos"], ARM_GEOMS), 3),
                "val_recon_loss": float(recon.mean()),
                "seconds": round(elapsed_before + time.perf_counter() - started, 1),
            }
            rows.append(row)
            for key in ("train_loss", "val_error_cm", "val_arm_error_cm", "val_recon_loss"):
                writer.add_scalar(f"{stage}/{key}", row[key], epoch + 1)
            if stage == "joints" and val_error < best["val_error_cm"]:
                best = {"val_error_cm": val_error, "state": _copy_state(model), "epoch": epoch + 1}
            bar.set_postfix(stage=stage, val_cm=f"{val_error:.2f}")
            state = {
                "config": config_dict,
                "model": model.state_dict(),
                "optimizer": optimizer.state_dict(),
                "ae_optimizer": ae_optimizer.state_dict(),
                "rows": rows,
                "best": best,
                "epoch": epoch + 1,
                "elapsed": elapsed_before + time.perf_counter() - started,
                "rng": torch.get_rng_state(),
            }
            atomic_write(checkpoint, lambda tmp, state=state: torch.save(state, tmp))
            write_csv(self.out / "metrics.csv", rows, list(row))
        bar.close()
        writer.close()

        _, recon_train = _predict(model, x_train)
        model.spec.recon_mean = float(recon_train.mean())
        model.spec.recon_std = float(recon_train.std())
        seconds = elapsed_before + time.perf_counter() - started
        summary = {
            "backbone": c.backbone,
            "input_size": model.spec.input_size,
            "train_frames": len(x_train),
            "val_frames": len(x_val),
            "best_epoch": best["epoch"],
            "val_error_cm": round(best["val_error_cm"], 3),
            "recon_mean": model.spec.recon_mean,
            "recon_std": model.spec.recon_std,
            "train_seconds": round(seconds, 1),
            "threads": c.threads,
        }
        VisualEncoder(model).save(self.out, {"training": summary, "config": config_dict})
        write_json(self.out / "train_summary.json", summary)
        return summary

    def _epoch(self, model, x, y, stage, optimizer, ae_optimizer) -> float:
        c = self.config
        order = torch.randperm(len(x))
        total, count = 0.0, 0
        if stage == "joints":
            model.train()
        else:
            model.eval()  # frozen backbone (batch-norm statistics included)
        for start in range(0, len(x) - c.batch_size + 1, c.batch_size):
            index = order[start : start + c.batch_size]
            if stage == "joints":
                joints, _ = model.predict(random_shift(x[index], c.shift))
                error = (joints.view(len(index), -1) - y[index]) / model.target_std
                loss = (error.square() * self.weights).mean()
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                optimizer.step()
            else:
                z = self._frozen_features(model, x)[index]
                loss = model.reconstruction_loss(z).mean()
                ae_optimizer.zero_grad(set_to_none=True)
                loss.backward()
                ae_optimizer.step()
            total += float(loss.detach()) * len(index)
            count += len(index)
        return total / max(count, 1)

    def _frozen_features(self, model: JointPredictor, x: torch.Tensor) -> torch.Tensor:
        """(N, d) backbone features of the training inputs, computed once: the backbone is
        frozen (eval mode) for the whole autoencoder stage."""
        if self.features is None:
            with torch.inference_mode():
                feats = [model.embed(x[i : i + 512]) for i in range(0, len(x), 512)]
            self.features = torch.cat(feats).clone()
        return self.features


def _copy_state(model: nn.Module) -> dict[str, torch.Tensor]:
    return {k: v.detach().clone() for k, v in model.state_dict().items()}


def train_encoder(
    config: EncoderTrainConfig, out: str | Path, progress: bool = True
) -> dict[str, Any]:
    """Train (or resume) an encoder into ``out``; returns the training summary."""
    return EncoderTraining(config, out, progress).run()


def auroc(negatives: np.ndarray, positives: np.ndarray) -> float:
    """Area under the ROC curve of a score separating ``positives`` (should score higher) from
    ``negatives``: P(score_pos > score_neg) + P(tie) / 2 (the Mann-Whitney statistic)."""
    from scipy.stats import rankdata

    neg, pos = np.asarray(negatives, float).ravel(), np.asarray(positives, float).ravel()
    if not len(neg) or not len(pos):
        raise ValueError("auroc needs at least one negative and one positive score.")
    ranks = rankdata(np.concatenate([neg, pos]))
    u = ranks[len(neg) :].sum() - len(pos) * (len(pos) + 1) / 2
    return float(u / (len(neg) * len(pos)))


def throughput(
    encoder: VisualEncoder, size: int = 128, frames: int = 2048, repeats: int = 3
) -> float:
    """Frames per second of ``encoder.encode`` on random uint8 frames of ``size`` pixels a view
    (each frame holds the encoder's views side by side)."""
    rng = np.random.default_rng(0)
    shape = (frames, size, size * encoder.spec.views, 3)
    batch = rng.integers(0, 256, shape, dtype=np.uint8)
    encoder.encode(batch[:64])  # warm-up (oneDNN kernel selection)
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        encoder.encode(batch)
        best = min(best, time.perf_counter() - t)
    return frames / best


def evaluate_encoder(encoder: VisualEncoder, data: str | Path) -> dict[str, Any]:
    """Held-out error (test split: unseen poses; the arms' also split into the camera's depth
    axis and its image plane) with 95% CIs over the test rollouts, OOD AUROC (test vs fallen
    frames), speed."""
    from seqreward.visual.rendering import camera_forward

    test = load_dataset(data, ("test",))
    fallen = load_dataset(data, ("fallen",))
    if not len(test["images"]) or not len(fallen["images"]):
        raise UsageError(f"{data} needs test and fallen frames; collect more --samples.")
    enc_test = encoder.encode(test["images"])
    enc_fallen = encoder.encode(fallen["images"])
    pred, u_test = split_encoding(enc_test)
    _, u_fallen = split_encoding(enc_fallen)
    size = int(test["images"].shape[1])
    depth, image_plane = depth_and_image_plane_error_cm(
        pred, test["geom_xpos"], camera_forward(), ARM_GEOMS
    )
    per_geom = 100.0 * np.linalg.norm(pred - test["geom_xpos"], axis=-1)  # (N, 18) cm
    all_geoms, arms = per_geom.mean(axis=1), per_geom[:, ARM_GEOMS].mean(axis=1)  # (N,) each
    rollouts = test["rollout"]  # a rollout's frames are not independent: resample whole ones

    def interval(errors: np.ndarray) -> list[float]:
        return [round(x, 3) for x in bootstrap_mean_ci(errors, groups=rollouts)]

    result = {
        "test_frames": len(pred),
        "test_rollouts": int(np.unique(rollouts).size),
        "fallen_frames": len(enc_fallen),
        "mean_geom_error_cm": round(float(all_geoms.mean()), 3),
        "mean_geom_error_cm_ci": interval(all_geoms),
        "mean_arm_error_cm": round(float(arms.mean()), 3),
        "mean_arm_error_cm_ci": interval(arms),
        "mean_arm_depth_error_cm": round(depth, 3),
        "mean_arm_image_plane_error_cm": round(image_plane, 3),
        "ood_auroc": round(auroc(u_test, u_fallen), 4),
        "ood_auroc_reconstruction": round(
            auroc(
                encoder.reconstruction_loss(test["images"]),
                encoder.reconstruction_loss(fallen["images"]),
            ),
            4,
        ),
        "uncertainty_test_mean": float(u_test.mean()),
        "uncertainty_fallen_mean": float(u_fallen.mean()),
        "frames_per_second": round(throughput(encoder, size), 1),
        "bf16": encoder.bf16,
        "threads": torch.get_num_threads(),
    }
    return result
