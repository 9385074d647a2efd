"""The visual encoder: frames -> predicted joint positions and an uncertainty (paper Sec. 4.2).

``JointPredictor`` is a backbone ``phi`` with an MLP head ``f`` regressing the 18 torso-relative
geom positions (54 numbers), plus an autoencoder ``g`` on the frozen backbone features whose
reconstruction loss (mean over features) measures how far a frame is from the training data.
:class:`VisualEncoder` bundles the network with its preprocessing and the offline loss statistics
and turns uint8 frames into an *encoding*: a float32 array (..., 55) whose first 54 entries are
the predicted geom positions (18 x 3, metres) and whose last entry is the uncertainty u(z) of
eq. (4). A model directory holds ``model.pt`` (state dict) and ``encoder.json`` (architecture,
preprocessing, statistics).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from seqreward.distance.visual import ENCODING_DIM, N_GEOMS, uncertainty
from seqreward.errors import UsageError
from seqreward.io import atomic_write, write_json
from seqreward.visual.backbones import build_backbone
from seqreward.visual.specs import EncoderSpec

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class JointPredictor(nn.Module):
    """phi (backbone) -> f (head, 54 outputs) and g (autoencoder on phi's features)."""

    def __init__(self, spec: EncoderSpec) -> None:
        super().__init__()
        self.spec = spec
        self.backbone = build_backbone(spec.backbone, spec.input_size)
        d = self.backbone.feature_dim * spec.views
        w = spec.head_width
        self.head = nn.Sequential(
            nn.Linear(d, w), nn.ReLU(), nn.Linear(w, w), nn.ReLU(), nn.Linear(w, 3 * N_GEOMS)
        )
        self.autoencoder = nn.Sequential(
            nn.Linear(d, spec.bottleneck), nn.Linear(spec.bottleneck, d)
        )
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1))
        # the head regresses standardised targets; these map them back to metres (set by training)
        self.register_buffer("target_mean", torch.zeros(3 * N_GEOMS))
        self.register_buffer("target_std", torch.ones(3 * N_GEOMS))

    def preprocess(self, frames: torch.Tensor) -> torch.Tensor:
        """uint8 (N, H, V * W, 3) -> normalised float (N, 3 V, input_size, input_size): each of
        the V views side by side is centre-cropped and resized on its own."""
        views = self.spec.views
        if frames.shape[2] % views:
            raise ValueError(
                f"frames {tuple(frames.shape)} are not {views} views side by side; render them "
                f"as the encoder's RenderSpec says (cameras {'+'.join(self.spec.cameras)})."
            )
        x = frames.permute(0, 3, 1, 2).float().div_(255.0)
        n, _, h, w = x.shape
        w //= views
        x = x.reshape(n, 3, h, views, w).permute(0, 3, 1, 2, 4).reshape(n * views, 3, h, w)
        side = round(min(h, w) * self.spec.crop)
        top, left = (h - side) // 2, (w - side) // 2
        x = x[..., top : top + side, left : left + side]
        size = self.spec.input_size
        if side != size:
            x = nn.functional.interpolate(x, size=(size, size), mode="bilinear", antialias=True)
        return ((x - self.mean) / self.std).reshape(n, 3 * views, size, size)

    def embed(self, x: torch.Tensor) -> torch.Tensor:
        """Preprocessed (N, 3 V, S, S) -> features z (N, V d): the backbone on each view."""
        n, size = len(x), x.shape[-1]
        # channels-last runs oneDNN's convolutions about twice as fast on the CPU
        views = x.reshape(-1, 3, size, size).contiguous(memory_format=torch.channels_last)
        return self.backbone(views).reshape(n, -1)

    def features(self, frames: torch.Tensor) -> torch.Tensor:
        """uint8 (N, H, V * W, 3) -> backbone features z (N, V d)."""
        return self.embed(self.preprocess(frames))

    def reconstruction_loss(self, z: torch.Tensor) -> torch.Tensor:
        """(N, d) -> (N,): ||g(z) - z||^2 / d (the release's per-feature normalisation).

        Always float32, also under bf16 autocast: the loss is a small difference of large
        numbers, and its offline statistics were computed in float32."""
        with torch.autocast("cpu", enabled=False):
            z = z.float()
            return (self.autoencoder(z) - z).square().mean(dim=1)

    def forward(self, frames: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """uint8 (N, H, V * W, 3) -> (joints (N, 18, 3), reconstruction loss (N,))."""
        return self.predict(self.preprocess(frames))

    def predict(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Preprocessed (N, 3 V, S, S) -> (joints (N, 18, 3) metres, reconstruction loss (N,))."""
        z = self.embed(x)
        joints = self.head(z) * self.target_std + self.target_mean
        return joints.view(-1, N_GEOMS, 3), self.reconstruction_loss(z)


def _bf16_supported() -> bool:
    try:
        return bool(
            torch.backends.mkldnn.is_available() and torch.ops.mkldnn._is_mkldnn_bf16_supported()
        )
    except (AttributeError, RuntimeError):
        return False


class VisualEncoder:
    """A trained :class:`JointPredictor` ready for inference on uint8 frames.

    Args:
        model: the network (its ``spec`` carries the statistics).
        batch_size: frames per forward pass.
        bf16: bfloat16 autocast (default: when the CPU supports it natively).
        threads: torch threads for inference (None leaves torch's setting).
    """

    def __init__(
        self,
        model: JointPredictor,
        batch_size: int = 512,
        bf16: bool | None = None,
        threads: int | None = None,
    ) -> None:
        self.model = model.eval()
        self.spec = model.spec
        self.batch_size = int(batch_size)
        self.bf16 = _bf16_supported() if bf16 is None else bool(bf16)
        self.threads = threads

    # -- persistence ----------------------------------------------------------------------------

    def save(self, directory: str | Path, extra: dict[str, Any] | None = None) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        state = self.model.state_dict()
        atomic_write(directory / "model.pt", lambda tmp: torch.save(state, tmp))
        write_json(directory / "encoder.json", {"spec": asdict(self.spec), **(extra or {})})
        return directory

    @classmethod
    def load(cls, directory: str | Path | None = None, **kwargs: Any) -> VisualEncoder:
        """Load a model directory or a shipped encoder by name (:data:`SHIPPED_ENCODERS`);
        None loads the shipped default."""
        directory = encoder_dir(directory)
        model = JointPredictor(load_spec(directory))
        model.load_state_dict(
            torch.load(directory / "model.pt", map_location="cpu", weights_only=True)
        )
        return cls(model, **kwargs)

    # -- inference ------------------------------------------------------------------------------

    def _batches(self, frames: np.ndarray):
        flat = np.asarray(frames)
        if flat.dtype != np.uint8 or flat.ndim < 4 or flat.shape[-1] != 3:
            raise ValueError(
                f"frames must be uint8 (..., H, W, 3) RGB images, got {flat.dtype} {flat.shape}."
            )
        lead = flat.shape[:-3]
        flat = flat.reshape(-1, *flat.shape[-3:])
        if self.threads:
            torch.set_num_threads(self.threads)
        with torch.inference_mode(), torch.autocast("cpu", torch.bfloat16, enabled=self.bf16):
            for start in range(0, len(flat), self.batch_size):
                yield (
                    lead,
                    torch.from_numpy(np.ascontiguousarray(flat[start : start + self.batch_size])),
                )

    def encode(self, frames: np.ndarray) -> np.ndarray:
        """uint8 (..., H, W, 3) -> float32 encodings (..., 55): geom positions (54), u(z) (1)."""
        parts, lead = [], ()
        for lead, batch in self._batches(frames):  # noqa: B007 (lead is used after the loop)
            joints, loss = self.model(batch)
            u = uncertainty(loss.float().numpy(), **self._stats())
            parts.append(
                np.concatenate([joints.float().reshape(len(batch), -1).numpy(), u[:, None]], 1)
            )
        out = np.concatenate(parts) if parts else np.zeros((0, ENCODING_DIM))
        return out.astype(np.float32).reshape(*lead, ENCODING_DIM)

    def features(self, frames: np.ndarray) -> np.ndarray:
        """uint8 (..., H, W, 3) -> float32 backbone features (..., d)."""
        parts, lead = [], ()
        for lead, batch in self._batches(frames):  # noqa: B007 (lead is used after the loop)
            parts.append(self.model.features(batch).float().numpy())
        return np.concatenate(parts).reshape(*lead, -1)

    def reconstruction_loss(self, frames: np.ndarray) -> np.ndarray:
        """uint8 (..., H, W, 3) -> float32 (...,) autoencoder losses."""
        parts, lead = [], ()
        for lead, batch in self._batches(frames):  # noqa: B007 (lead is used after the loop)
            parts.append(self.model(batch)[1].float().numpy())
        return np.concatenate(parts).reshape(lead)

    def _stats(self) -> dict[str, float]:
        s = self.spec
        return {
            "mean": s.recon_mean,
            "std": s.recon_std,
            "k_sigma": s.k_sigma,
            "epsilon": s.epsilon,
        }


def load_spec(directory: str | Path | None = None) -> EncoderSpec:
    """The :class:`EncoderSpec` of a model directory or shipped encoder (its ``encoder.json``)."""
    return EncoderSpec(**json.loads((encoder_dir(directory) / "encoder.json").read_text())["spec"])


#: Encoders shipped in the package (trained by ``seqreward encoder train``, see the README), by
#: the cameras they read: ``front`` the release's front camera alone, as the paper does (v3);
#: ``front+top`` that camera and a top camera side by side (v4), which sees depth.
SHIPPED_ENCODERS = {"front": "data/encoder-front", "front+top": "data/encoder-front-top"}
DEFAULT_ENCODER = "front+top"


def is_shipped(name_or_path: str | Path | None) -> bool:
    """Whether ``name_or_path`` names a shipped encoder (None: the default) rather than a model
    directory (a directory of that name in the working directory wins)."""
    name = DEFAULT_ENCODER if name_or_path is None else str(name_or_path)
    return name in SHIPPED_ENCODERS and not Path(name).is_dir()


def encoder_dir(name_or_path: str | Path | None = None) -> Path:
    """The directory of an encoder: a model directory, or the name of a shipped encoder
    (:data:`SHIPPED_ENCODERS`; None: :data:`DEFAULT_ENCODER`)."""
    from importlib import resources

    name = DEFAULT_ENCODER if name_or_path is None else str(name_or_path)
    if is_shipped(name):
        package = resources.files("seqreward.visual").joinpath(SHIPPED_ENCODERS[name])
        return Path(str(package))
    directory = Path(name_or_path)
    if not (directory / "encoder.json").is_file():
        raise UsageError(
            f"{directory} is not an encoder directory (no encoder.json): give a model directory "
            f"(`seqreward encoder train --data DIR --out MODEL_DIR`) or a shipped encoder "
            f"({', '.join(SHIPPED_ENCODERS)})."
        )
    return directory
