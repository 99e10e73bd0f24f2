"""Image encoders: (B, 3, S, S) uint8 or float images -> (B, F) features.

``resnet18`` / ``resnet34``: torchvision ResNets with every BatchNorm replaced by GroupNorm (as
Diffusion Policy does, since batch statistics mix embodiments and views), global average pool.
From scratch by default; ``weights_path`` loads ImageNet weights from a local file (nothing is
downloaded at run time). ``small_cnn``: a few strided conv layers sized for CPU runs.
Images are scaled to [0, 1] and normalised with ImageNet statistics inside the encoder.
"""

from __future__ import annotations

from pathlib import Path

import torch
import torchvision
from torch import nn

_MEAN = (0.485, 0.456, 0.406)
_STD = (0.229, 0.224, 0.225)


class _Normalise(nn.Module):
    def __init__(self):
        super().__init__()
        self.register_buffer("mean", torch.tensor(_MEAN).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor(_STD).view(1, 3, 1, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if x.dtype == torch.uint8:
            x = x.float() / 255.0
        return (x - self.mean) / self.std


def replace_batchnorm(module: nn.Module, channels_per_group: int = 16) -> nn.Module:
    """Replace every BatchNorm2d in ``module`` (in place) by GroupNorm(C / channels_per_group)."""
    for name, child in module.named_children():
        if isinstance(child, nn.BatchNorm2d):
            c = child.num_features
            setattr(module, name, nn.GroupNorm(max(1, c // channels_per_group), c))
        else:
            replace_batchnorm(child, channels_per_group)
    return module


class ResNetEncoder(nn.Module):
    def __init__(self, arch: str = "resnet18", weights_path: str | None = None):
        super().__init__()
        net = getattr(torchvision.models, arch)(weights=None)
        if weights_path is not None:
            path = Path(weights_path)
            if not path.is_file():
                raise FileNotFoundError(
                    f"no encoder weights at {weights_path} (a local torchvision state_dict file)"
                )
            net.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
        self.out_dim = net.fc.in_features
        net.fc = nn.Identity()
        self.net = replace_batchnorm(net)
        self.normalise = _Normalise()

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.net(self.normalise(images))


class SmallCNN(nn.Module):
    """4 strided 3x3 conv blocks (GroupNorm, ReLU) + global average pool + linear."""

    def __init__(self, channels: tuple[int, ...] = (32, 64, 128, 128), out_dim: int = 128):
        super().__init__()
        layers, c_in = [], 3
        for c in channels:
            layers += [
                nn.Conv2d(c_in, c, 3, stride=2, padding=1),
                nn.GroupNorm(8, c),
                nn.ReLU(inplace=True),
            ]
            c_in = c
        self.net = nn.Sequential(
            *layers, nn.AdaptiveAvgPool2d(1), nn.Flatten(), nn.Linear(c_in, out_dim)
        )
        self.normalise = _Normalise()
        self.out_dim = out_dim

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.net(self.normalise(images))


def resnet18(weights_path: str | None = None) -> ResNetEncoder:
    return ResNetEncoder("resnet18", weights_path)


def resnet34(weights_path: str | None = None) -> ResNetEncoder:
    return ResNetEncoder("resnet34", weights_path)


def small_cnn(channels: tuple[int, ...] = (32, 64, 128, 128), out_dim: int = 128) -> SmallCNN:
    return SmallCNN(tuple(channels), out_dim)
