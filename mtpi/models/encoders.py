"""Image encoders: (B, 3, S, S) uint8 or float images -> (B, F) features.

``resnet18`` / ``resnet34``: torchvision ResNets with every BatchNorm replaced by GroupNorm (as
Diffusion Policy does, since batch statistics mix embodiments and views), global average pool.
From scratch by default; ``weights_path`` loads ImageNet weights from a local file (nothing is
downloaded at run time). ``small_cnn``: a few strided conv layers sized for CPU runs. ``pool`` picks how the feature map
becomes a vector: ``avg`` (global average, the paper's) or ``spatial_softmax`` (robomimic /
Diffusion Policy: expected image coordinates of learned keypoints, which keeps *where* things
are; a small network learns object positions far faster with it).
uint8 images are scaled to [0, 1] (float images must already be; others are refused) and normalised with ImageNet statistics inside the encoder.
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
        elif float(x.detach().amax()) > 1.0 + 1e-3:  # 0-255 floats: the closed-loop bug once
            raise ValueError("float images must be in [0, 1]; pass uint8 frames or divide by 255")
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


class SpatialSoftmax(nn.Module):
    """(B, C, H, W) -> (B, 2 * num_kp): softmax over the map of each learned keypoint channel,
    then its expected (x, y) in [-1, 1]."""

    def __init__(self, in_channels: int, num_kp: int = 32):
        super().__init__()
        self.proj = nn.Conv2d(in_channels, num_kp, 1)
        self.out_dim = 2 * num_kp

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, _, h, w = x.shape
        attn = self.proj(x).flatten(2).softmax(-1)  # (B, N, H*W)
        ys, xs = torch.meshgrid(
            torch.linspace(-1, 1, h, device=x.device),
            torch.linspace(-1, 1, w, device=x.device),
            indexing="ij",
        )
        grid = torch.stack([xs.flatten(), ys.flatten()], -1).to(attn.dtype)  # (H*W, 2)
        return (attn @ grid).flatten(1)


class GlobalAvgPool(nn.Module):
    def __init__(self, in_channels: int):
        super().__init__()
        self.out_dim = in_channels

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.mean(dim=(2, 3))


def make_pool(kind: str, in_channels: int, num_kp: int = 32) -> nn.Module:
    if kind == "avg":
        return GlobalAvgPool(in_channels)
    if kind == "spatial_softmax":
        return SpatialSoftmax(in_channels, num_kp)
    raise ValueError(f"pool must be avg or spatial_softmax, got {kind!r}")


class ResNetEncoder(nn.Module):
    def __init__(self, arch: str = "resnet18", weights_path: str | None = None, pool: str = "avg"):
        super().__init__()
        net = getattr(torchvision.models, arch)(weights=None)
        if weights_path is not None:
            path = Path(weights_path)
            if not path.is_file():
                raise FileNotFoundError(
                    f"no encoder weights at {weights_path} (a local torchvision state_dict file)"
                )
            net.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
        channels = net.fc.in_features
        net = replace_batchnorm(net)
        self.net = nn.Sequential(*list(net.children())[:-2])  # up to the last conv stage
        self.pool = make_pool(pool, channels)
        self.out_dim = self.pool.out_dim
        self.map_channels = channels
        self.normalise = _Normalise()

    def feature_map(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, S, S) -> (B, map_channels, S/32, S/32), before the pool (ACT's tokens)."""
        return self.net(self.normalise(images))

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.pool(self.feature_map(images))


class SmallCNN(nn.Module):
    """Strided 3x3 conv blocks (GroupNorm, ReLU), a pool (see module doc), a linear layer."""

    def __init__(
        self,
        channels: tuple[int, ...] = (32, 64, 128, 128),
        out_dim: int = 128,
        pool: str = "spatial_softmax",
    ):
        super().__init__()
        layers, c_in = [], 3
        for c in channels:
            layers += [
                nn.Conv2d(c_in, c, 3, stride=2, padding=1),
                nn.GroupNorm(8, c),
                nn.ReLU(inplace=True),
            ]
            c_in = c
        pooling = make_pool(pool, c_in)
        self.net = nn.Sequential(*layers, pooling, nn.Linear(pooling.out_dim, out_dim))
        self.normalise = _Normalise()
        self.out_dim, self.map_channels, self._n_conv = out_dim, c_in, len(layers)

    def feature_map(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, S, S) -> (B, map_channels, S / 2^n, S / 2^n), before the pool."""
        return self.net[: self._n_conv](self.normalise(images))

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.net(self.normalise(images))


def resnet18(weights_path: str | None = None, pool: str = "avg") -> ResNetEncoder:
    return ResNetEncoder("resnet18", weights_path, pool)


def resnet34(weights_path: str | None = None, pool: str = "avg") -> ResNetEncoder:
    return ResNetEncoder("resnet34", weights_path, pool)


def small_cnn(
    channels: tuple[int, ...] = (32, 64, 128, 128),
    out_dim: int = 128,
    pool: str = "spatial_softmax",
) -> SmallCNN:
    return SmallCNN(tuple(channels), out_dim, pool)
