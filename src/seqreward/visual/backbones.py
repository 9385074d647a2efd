"""Image backbones in plain torch: small CNNs for the CPU (a flattened-map one, the default, and
one read out by spatial-softmax keypoints) and ResNet-18/50.

The ResNets use torchvision's parameter names (``conv1``, ``bn1``, ``layer1.0.conv1``,
``layer1.0.downsample.0``, ...), so an ImageNet checkpoint saved by torchvision
(``torch.save(resnet50(weights=...).state_dict(), PATH)``) loads with :func:`load_pretrained`.
Every backbone maps (N, 3, H, W) float images to (N, ``feature_dim``) features.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import torch
from torch import nn

from seqreward.visual.specs import BACKBONES, check_backbone


def conv_stack(layers: list[tuple[int, int, int]]) -> nn.Sequential:
    """3x3 convolution, batch norm and ReLU per ``(c_in, c_out, stride)``, in one Sequential."""
    modules: list[nn.Module] = []
    for c_in, c_out, stride in layers:
        modules += [
            nn.Conv2d(c_in, c_out, 3, stride=stride, padding=1, bias=False),
            nn.BatchNorm2d(c_out),
            nn.ReLU(inplace=True),
        ]
    return nn.Sequential(*modules)


class SmallCNN(nn.Module):
    """Four stride-2 3x3 convolutions, then a linear layer over the flattened 4x4 map.

    Spatial layout matters for joint positions, so the map is flattened, not averaged.
    """

    def __init__(self, input_size: int = 64, width: int = 32, feature_dim: int = 256) -> None:
        super().__init__()
        if input_size % 16:
            raise ValueError(f"input_size must be a multiple of 16, got {input_size}.")
        channels = [3, width, 2 * width, 4 * width, 4 * width]
        self.features = conv_stack([(a, b, 2) for a, b in itertools.pairwise(channels)])
        side = input_size // 16
        self.project = nn.Sequential(
            nn.Flatten(), nn.Linear(channels[-1] * side * side, feature_dim), nn.ReLU(inplace=True)
        )
        self.feature_dim = feature_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.project(self.features(x))


class SpatialSoftmax(nn.Module):
    """(N, C, H, W) maps -> (N, 2C) expected image coordinates in [-1, 1], one (x, y) per channel.

    A softmax over each channel's H x W positions (learned temperature) weights a coordinate grid:
    a differentiable arg-max, so a channel that fires on a hand reports where the hand is to
    sub-pixel precision (Levine et al., deep spatial autoencoders), which a linear layer over a
    4 x 4 map cannot.
    """

    def __init__(self, height: int, width: int) -> None:
        super().__init__()
        ys, xs = torch.meshgrid(
            torch.linspace(-1.0, 1.0, height), torch.linspace(-1.0, 1.0, width), indexing="ij"
        )
        self.register_buffer("grid", torch.stack([xs.reshape(-1), ys.reshape(-1)], dim=1))
        self.log_temperature = nn.Parameter(torch.zeros(()))

    def forward(self, maps: torch.Tensor) -> torch.Tensor:
        n, c = maps.shape[:2]
        weights = torch.softmax(maps.flatten(2) / self.log_temperature.exp(), dim=-1)  # (N, C, HW)
        return (weights @ self.grid.to(weights.dtype)).reshape(n, 2 * c)


class KeypointCNN(nn.Module):
    """Four 3x3 convolutions down to a quarter-resolution map, read two ways: spatial-softmax
    keypoints (where each channel fires) and a linear layer over the map pooled to 4 x 4 (what
    the scene looks like, which the autoencoder's uncertainty needs).
    """

    def __init__(self, input_size: int = 64, width: int = 32, feature_dim: int = 256) -> None:
        super().__init__()
        if input_size % 16:
            raise ValueError(f"input_size must be a multiple of 16, got {input_size}.")
        channels = 2 * width
        if feature_dim <= 2 * channels:
            raise ValueError(f"feature_dim must exceed {2 * channels}, got {feature_dim}.")
        self.features = conv_stack(
            [(3, width, 2), (width, channels, 2), (channels, channels, 1), (channels, channels, 1)]
        )
        side = input_size // 4
        self.keypoints = SpatialSoftmax(side, side)
        self.appearance = nn.Sequential(
            nn.AdaptiveAvgPool2d(4),
            nn.Flatten(),
            nn.Linear(channels * 16, feature_dim - 2 * channels),
            nn.ReLU(inplace=True),
        )
        self.feature_dim = feature_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        maps = self.features(x)
        return torch.cat([self.keypoints(maps), self.appearance(maps)], dim=1)


class BasicBlock(nn.Module):
    expansion = 1

    def __init__(self, c_in: int, planes: int, stride: int = 1) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(c_in, planes, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.relu = nn.ReLU(inplace=True)
        self.conv2 = nn.Conv2d(planes, planes, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.downsample = _downsample(c_in, planes * self.expansion, stride)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.bn2(self.conv2(out))
        return self.relu(out + identity)


class Bottleneck(nn.Module):
    """torchvision's ResNet v1.5 bottleneck (the stride sits on the 3x3 convolution)."""

    expansion = 4

    def __init__(self, c_in: int, planes: int, stride: int = 1) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(c_in, planes, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.conv2 = nn.Conv2d(planes, planes, 3, stride, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.conv3 = nn.Conv2d(planes, planes * self.expansion, 1, bias=False)
        self.bn3 = nn.BatchNorm2d(planes * self.expansion)
        self.relu = nn.ReLU(inplace=True)
        self.downsample = _downsample(c_in, planes * self.expansion, stride)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        identity = x if self.downsample is None else self.downsample(x)
        out = self.relu(self.bn1(self.conv1(x)))
        out = self.relu(self.bn2(self.conv2(out)))
        out = self.bn3(self.conv3(out))
        return self.relu(out + identity)


def _downsample(c_in: int, c_out: int, stride: int) -> nn.Module | None:
    if stride == 1 and c_in == c_out:
        return None
    return nn.Sequential(nn.Conv2d(c_in, c_out, 1, stride, bias=False), nn.BatchNorm2d(c_out))


class ResNet(nn.Module):
    """torchvision's ResNet without the classifier: ``fc`` is omitted, features are pooled."""

    def __init__(self, block: type[BasicBlock] | type[Bottleneck], layers: list[int]) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(3, 64, 7, 2, 3, bias=False)
        self.bn1 = nn.BatchNorm2d(64)
        self.relu = nn.ReLU(inplace=True)
        self.maxpool = nn.MaxPool2d(3, 2, 1)
        c_in = 64
        for index, (planes, blocks) in enumerate(
            zip((64, 128, 256, 512), layers, strict=True), start=1
        ):
            stride = 1 if index == 1 else 2
            stage = []
            for b in range(blocks):
                stage.append(block(c_in, planes, stride if b == 0 else 1))
                c_in = planes * block.expansion
            setattr(self, f"layer{index}", nn.Sequential(*stage))
        self.avgpool = nn.AdaptiveAvgPool2d(1)
        self.feature_dim = c_in
        for module in self.modules():
            if isinstance(module, nn.Conv2d):
                nn.init.kaiming_normal_(module.weight, mode="fan_out", nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        x = self.layer4(self.layer3(self.layer2(self.layer1(x))))
        return torch.flatten(self.avgpool(x), 1)


def build_backbone(name: str, input_size: int | None = None) -> nn.Module:
    """A backbone by name (:data:`BACKBONES`); ``input_size`` only shapes the small CNN."""
    if name == "cnn":
        return SmallCNN(input_size or BACKBONES["cnn"]["input_size"])
    if name == "cnn-keypoints":
        return KeypointCNN(input_size or BACKBONES["cnn-keypoints"]["input_size"])
    if name == "resnet18":
        return ResNet(BasicBlock, [2, 2, 2, 2])
    if name == "resnet50":
        return ResNet(Bottleneck, [3, 4, 6, 3])
    check_backbone(name)
    raise AssertionError(name)  # BACKBONES lists a name without a builder


def load_pretrained(backbone: nn.Module, path: str | Path) -> None:
    """Load a torchvision-format state dict (a classifier's ``fc.*`` entries are ignored).

    Raises ValueError naming the mismatched keys when the file is not a matching checkpoint.
    """
    state = torch.load(Path(path), map_location="cpu", weights_only=True)
    if isinstance(state, dict) and "state_dict" in state:
        state = state["state_dict"]
    state = {k.removeprefix("module."): v for k, v in state.items()}
    state = {k: v for k, v in state.items() if not k.startswith("fc.")}
    own = backbone.state_dict()
    missing = [k for k in own if k not in state]
    unexpected = [k for k in state if k not in own]
    wrong = [k for k in own if k in state and tuple(state[k].shape) != tuple(own[k].shape)]
    if missing or unexpected or wrong:
        raise ValueError(
            f"{path} does not match this backbone: missing {missing[:3]}, unexpected "
            f"{unexpected[:3]}, wrong shape {wrong[:3]}; give a torchvision checkpoint of the "
            "same architecture."
        )
    backbone.load_state_dict(state)
