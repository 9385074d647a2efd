"""What the visual encoder is, in plain data: the backbone table, the model's architecture and
preprocessing (:class:`EncoderSpec`) and a training run's settings (:class:`EncoderTrainConfig`).

Torch-free, so the command line builds ``encoder train``'s flags (and ``seqreward --help``)
without importing torch; the networks are in :mod:`seqreward.visual.backbones` and
:mod:`seqreward.visual.encoder`, the training in :mod:`seqreward.visual.train`.
"""

from __future__ import annotations

from dataclasses import dataclass

from seqreward.visual.rendering import RenderSpec

BACKBONES = {
    "cnn": {"input_size": 64, "head_width": 256},
    "cnn-keypoints": {"input_size": 64, "head_width": 256},
    "resnet18": {"input_size": 224, "head_width": 1024},
    "resnet50": {"input_size": 224, "head_width": 1024},
}


def check_backbone(name: str) -> None:
    """Raise ValueError naming the valid backbones when ``name`` is not one."""
    if name not in BACKBONES:
        raise ValueError(f"unknown backbone {name!r}; valid backbones are {', '.join(BACKBONES)}.")


@dataclass
class EncoderSpec:
    """Architecture and preprocessing of a :class:`JointPredictor`.

    Attributes:
        backbone: ``cnn``, ``resnet18`` or ``resnet50``.
        input_size: square network input in pixels (frames are centre-cropped, then resized).
        crop: fraction of the frame side kept by the centre crop (the humanoid is centred by the
            tracking camera; the paper keeps 224/256).
        head_width: hidden width of the 3-layer head (1024 in the paper).
        bottleneck: autoencoder code size (32).
        frame_size: side of the rendered frames the model was trained on (the dataset's; the
            env renders learner frames at this size).
        view, scene, cameras: the field of view, the scene and the views of those frames (the
            dataset's :class:`~seqreward.visual.rendering.RenderSpec`; learner and demo frames are
            rendered the same way). With several cameras each view goes through the backbone
            on its own and the head reads their features side by side.
        k_sigma, epsilon: the uncertainty's spread and floor (2 and 1).
        recon_mean, recon_std: offline reconstruction-loss statistics (set by training).
    """

    backbone: str = "cnn"
    input_size: int = 64
    crop: float = 0.75
    head_width: int = 256
    bottleneck: int = 32
    frame_size: int = 128
    view: float = 1.0
    scene: str = "fast"
    cameras: tuple[str, ...] = ("front",)
    k_sigma: float = 2.0
    epsilon: float = 1.0
    recon_mean: float = 0.0
    recon_std: float = 1.0

    def __post_init__(self) -> None:
        check_backbone(self.backbone)
        if not 0.1 <= self.crop <= 1.0:
            raise ValueError(f"crop must be in [0.1, 1], got {self.crop}.")
        if self.k_sigma <= 0 or self.epsilon <= 0:
            raise ValueError("k_sigma and epsilon must be > 0.")
        self.cameras = self.render_spec().cameras  # validates frame_size, view and cameras

    @property
    def views(self) -> int:
        """Views per frame (side by side)."""
        return len(self.cameras)

    def render_spec(self):
        """How frames for this model are rendered: a
        :class:`~seqreward.visual.rendering.RenderSpec`."""
        return RenderSpec(self.frame_size, self.view, self.scene, self.cameras)


@dataclass
class EncoderTrainConfig:
    """Everything that defines an encoder training run.

    Attributes:
        data: dataset directory (``seqreward collect humanoid``).
        backbone: ``cnn`` (CPU default), ``resnet18`` or ``resnet50`` (the paper's).
        input_size: network input side; None = the backbone's default (64 / 224).
        crop: centre-crop fraction before resizing (1: none; datasets rendered with a narrowed
            ``view`` already hold only what the encoder reads).
        epochs: joint-predictor epochs (100 in the paper).
        ae_epochs: autoencoder epochs on the frozen features.
        batch_size, learning_rate, momentum: SGD settings (16, 0.008, 0.875).
        pretrained: a torchvision state dict for the ResNet backbones (ImageNet weights).
        shift: random-shift augmentation, in network-input pixels (0: none).
        arm_weight: weight of the arm geoms' (12-17) squared errors relative to the others'.
        seed: RNG seed.
        threads: torch threads.
    """

    data: str
    backbone: str = "cnn"
    input_size: int | None = None
    crop: float = 1.0
    epochs: int = 30
    ae_epochs: int = 20
    batch_size: int = 16
    learning_rate: float = 0.008
    momentum: float = 0.875
    pretrained: str | None = None
    shift: int = 0
    arm_weight: float = 1.0
    seed: int = 0
    threads: int = 2

    def __post_init__(self) -> None:
        check_backbone(self.backbone)
        for name in ("epochs", "ae_epochs", "batch_size"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}.")
        if int(self.shift) < 0:
            raise ValueError(f"shift must be >= 0 pixels, got {self.shift}.")
        if not self.arm_weight > 0:
            raise ValueError(f"arm_weight must be > 0, got {self.arm_weight}.")
        if self.pretrained and not self.backbone.startswith("resnet"):
            raise ValueError(
                "--pretrained loads torchvision ResNet weights; use a resnet backbone."
            )

    def spec(self) -> EncoderSpec:
        defaults = BACKBONES[self.backbone]
        return EncoderSpec(
            backbone=self.backbone,
            input_size=self.input_size or defaults["input_size"],
            crop=self.crop,
            head_width=defaults["head_width"],
        )
