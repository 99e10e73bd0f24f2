"""What a training run reports about its losses besides their values.

``term_grad_norms``: the gradient norm of each weighted loss term on the policy's probed
parameters (MT-π: the image encoder), measured separately with ``autograd.grad`` on the batch of
a log step, and each alignment term's ratio to the diffusion term: a term whose gradient dwarfs
the task's steers the encoder alone. ``FeatureAlarm``: warns once when the logged
``feature_std`` falls below ``low`` (collapse) or rises above ``high`` (inflation) times the
median of the values logged so far after the LR warm-up, and keeps the messages for
``results.json``. Against a running median because a fresh encoder's features are tiny and grow
~30x as they become informative (quickstart: std 0.0026 at step 50, 0.08 at step 150): a fixed
early reference fired on healthy runs.
"""

from __future__ import annotations

import logging

import numpy as np
import torch

log = logging.getLogger(__name__)


def term_grad_norms(policy, losses: dict, progress: float) -> dict[str, float]:
    """{``grad/<term>``: L2 norm, ``grad/<term>_over_diffusion``: ratio}; {} for a policy whose
    ``loss_terms`` or ``probe_parameters`` are empty. The graph is retained for the training
    backward."""
    params = list(policy.probe_parameters())
    if not params:
        return {}
    out = {}
    for name, term in policy.loss_terms(losses, progress).items():
        if not term.requires_grad:
            continue
        grads = torch.autograd.grad(term, params, retain_graph=True, allow_unused=True)
        norms = [torch.linalg.vector_norm(g) for g in grads if g is not None]
        out[f"grad/{name}"] = float(torch.linalg.vector_norm(torch.stack(norms))) if norms else 0.0
    base = out.get("grad/diffusion")
    for name in [k for k in out if k != "grad/diffusion"]:
        if base:
            out[f"{name}_over_diffusion"] = out[name] / base
    return out


class FeatureAlarm:
    """Collapse / inflation alarm on the logged ``train/feature_std``, against the median of the
    values logged so far after the warm-up."""

    def __init__(self, low: float = 0.05, high: float = 20.0, start_step: int = 0):
        self.low, self.high, self.start_step = low, high, start_step
        self.history: list[float] = []
        self.messages: list[str] = []

    @property
    def median(self) -> float | None:
        return float(np.median(self.history)) if self.history else None

    def check(self, step: int, row: dict) -> None:
        std = row.get("train/feature_std")
        if std is None or step <= self.start_step:
            return
        self.history.append(float(std))
        ratio = std / max(self.median, 1e-12)
        if ratio < self.low:
            self._warn("collapsed", step, std, ratio)
        elif ratio > self.high:
            self._warn("inflated", step, std, ratio)

    def _warn(self, kind: str, step: int, std: float, ratio: float) -> None:
        if any(kind in m for m in self.messages):
            return
        msg = (
            f"image features {kind} at step {step}: feature std {std:.3g} is "
            f"{ratio:.3g}x the median {self.median:.3g} of the values logged so far"
        )
        self.messages.append(f"warning: {msg}")  # as the records have always kept it
        log.warning(msg)

    def state_dict(self) -> dict:
        return {"history": list(self.history), "messages": list(self.messages)}

    def load_state_dict(self, state: dict) -> None:
        self.history, self.messages = list(state["history"]), list(state["messages"])
