"""Observations stacked the way the action policies' training samples are, and the affine
normaliser every learned policy keeps in its state dict (actions, proprioception, MT-π's
offsets)."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from mtpi.core.schema import WRIST_VIEW
from mtpi.data.images import resize_frames
from mtpi.policies.base import Observation


def stack_observations(
    obs: Observation, cameras: tuple[str, ...], image_size: int
) -> tuple[torch.Tensor, torch.Tensor]:
    """The history and the current observation as one sample of ``ActionWindowDataset``:
    images (T, N, 3, S, S) uint8 of ``cameras`` (resized as the training frames were) and
    proprio (T, 11) float32, oldest first."""
    steps = (*obs.history, obs)
    names = [c.name for c in obs.cameras]
    images, proprio = [], []
    for o in steps:
        frames = []
        for cam in cameras:
            if cam == WRIST_VIEW:
                frames.append(o.wrist)
            else:
                frames.append(o.images[names.index(cam)])
        images.append(resize_frames(np.stack(frames), image_size).transpose(0, 3, 1, 2))
        proprio.append(o.proprio)
    return torch.from_numpy(np.stack(images)), torch.from_numpy(np.stack(proprio))


class Normaliser(nn.Module):
    """Per-dimension affine normalisation kept in the state dict; ``fit`` on training data.

    ``minmax`` (Diffusion Policy, MT-π's offsets): x -> 2 (x - low) / (high - low) - 1, into
    [-1, 1], NaN ignored; ``meanstd`` (ACT): x -> (x - mean) / std. A scale below ``min_scale``
    is raised to it; without one, a dimension that never changes is only shifted (scale 1)."""

    def __init__(self, dim: int, mode: str = "minmax", min_scale: float | None = None):
        super().__init__()
        if mode not in ("minmax", "meanstd"):
            raise ValueError(f"normaliser mode must be minmax or meanstd, got {mode!r}")
        self.mode, self.min_scale = mode, min_scale
        self.register_buffer("shift", torch.zeros(dim))
        self.register_buffer("scale", torch.ones(dim))

    def fit(self, x: np.ndarray) -> None:
        """Statistics of x (..., dim), every leading index a sample."""
        x = np.asarray(x, np.float64).reshape(-1, self.shift.numel())
        if self.mode == "minmax":
            lo, hi = np.nanmin(x, 0), np.nanmax(x, 0)
            shift, scale = (lo + hi) / 2, (hi - lo) / 2
        else:
            shift, scale = x.mean(0), x.std(0)
        if self.min_scale is None:
            scale = np.where(scale < 1e-6, 1.0, scale)
        else:
            scale = np.maximum(scale, self.min_scale)
        self.shift.copy_(torch.as_tensor(shift))
        self.scale.copy_(torch.as_tensor(scale))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.shift) / self.scale

    def inverse(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.scale + self.shift
