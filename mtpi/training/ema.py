"""Exponential moving average of a model's weights (Diffusion Policy's warm-up schedule).

decay(n) = min(max_decay, 1 - (1 + n) ** -power) at the n-th update (0 at the first: a copy),
so the average follows the online weights closely early in training and slowly later.
Floating-point buffers (e.g. a policy's normaliser) are averaged too, so a buffer that never
changes stays exactly the model's. One fused ``_foreach_lerp_`` per update over tensor lists
cached once (torch's ``AveragedModel`` rebuilds and regroups them at every step).
"""

from __future__ import annotations

import copy
import itertools

import torch
from torch import nn


def ema_decay(num_updates: int, power: float = 0.75, max_decay: float = 0.9999) -> float:
    return min(max_decay, max(0.0, 1.0 - (1.0 + num_updates) ** -power))


def _floats(model: nn.Module) -> list[torch.Tensor]:
    tensors = itertools.chain(model.parameters(), model.buffers())
    return [t.detach() for t in tensors if t.is_floating_point()]


class EMA:
    """``module``: the averaged copy of ``model``; call ``update()`` after each optimizer step."""

    def __init__(self, model: nn.Module, power: float = 0.75, max_decay: float = 0.9999):
        self.module = copy.deepcopy(model).requires_grad_(False)
        self.power, self.max_decay, self.num_updates = power, max_decay, 0
        self._src, self._dst = _floats(model), _floats(self.module)

    @torch.no_grad()
    def update(self) -> None:
        decay = ema_decay(self.num_updates, self.power, self.max_decay)
        torch._foreach_lerp_(self._dst, self._src, 1.0 - decay)
        self.num_updates += 1

    def state_dict(self) -> dict:
        return {"module": self.module.state_dict(), "num_updates": self.num_updates}

    def load_state_dict(self, state: dict) -> None:
        self.module.load_state_dict(state["module"])  # in place: the cached lists stay valid
        self.num_updates = state["num_updates"]
