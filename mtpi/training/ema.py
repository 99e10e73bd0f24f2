"""Exponential moving average of a model's weights (Diffusion Policy's warm-up schedule).

decay(n) = min(max_decay, 1 - (1 + n) ** -power) after n updates, so the average follows the
online weights closely early in training and slowly later. Built on torch's ``AveragedModel``.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.optim.swa_utils import AveragedModel


def ema_decay(num_updates: int, power: float = 0.75, max_decay: float = 0.9999) -> float:
    return min(max_decay, max(0.0, 1.0 - (1.0 + num_updates) ** -power))


def make_ema(model: nn.Module, power: float = 0.75, max_decay: float = 0.9999) -> AveragedModel:
    """An ``AveragedModel`` copy of ``model``; call ``update_parameters(model)`` after each step.

    Buffers (e.g. a policy's normaliser) are averaged too, so they are always the model's."""

    @torch.no_grad()
    def average(avg: list[torch.Tensor], cur: list[torch.Tensor], n: torch.Tensor) -> None:
        floats = [(a, c) for a, c in zip(avg, cur, strict=True) if a.is_floating_point()]
        if floats:
            a, c = zip(*floats, strict=True)
            torch._foreach_lerp_(list(a), list(c), 1.0 - ema_decay(int(n), power, max_decay))

    return AveragedModel(model, multi_avg_fn=average, use_buffers=True)
