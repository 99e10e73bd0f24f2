"""What a training run reports about its losses besides their values.

``term_grad_norms``: the gradient norm of each weighted loss term on the policy's probed
parameters (MT-π: the image encoder), measured separately with ``autograd.grad`` on the batch of
a log step, and each alignment term's ratio to the diffusion term: a term whose gradient dwarfs
the task's steers the encoder alone. ``FeatureAlarm``: warns once when the logged
``feature_std`` falls below ``low`` or rises above ``high`` times its first logged value (the
features collapse, or inflate), and keeps the message for ``results.json``.
"""

from __future__ import annotations

import sys

import torch


def term_grad_norms(policy, losses: dict, progress: float) -> dict[str, float]:
    """{``grad/<term>``: L2 norm, ``grad/<term>_over_diffusion``: ratio}; {} for a policy without
    ``loss_terms`` / ``probe_parameters``. The graph is retained for the training backward."""
    if not (hasattr(policy, "loss_terms") and hasattr(policy, "probe_parameters")):
        return {}
    params = list(policy.probe_parameters())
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
    """Collapse / inflation alarm on the logged ``train/feature_std``."""

    def __init__(self, low: float = 0.05, high: float = 20.0):
        self.low, self.high = low, high
        self.first: float | None = None
        self.messages: list[str] = []

    def check(self, step: int, row: dict) -> None:
        std = row.get("train/feature_std")
        if std is None:
            return
        if self.first is None:
            self.first = std
            return
        ratio = std / max(self.first, 1e-12)
        kind = "collapsed" if ratio < self.low else "inflated" if ratio > self.high else None
        if kind and not any(kind in m for m in self.messages):
            msg = (
                f"warning: image features {kind} at step {step}: feature std {std:.3g} is "
                f"{ratio:.3g}x its first logged value {self.first:.3g}"
            )
            self.messages.append(msg)
            print(msg, file=sys.stderr)

    def state_dict(self) -> dict:
        return {"first": self.first, "messages": list(self.messages)}

    def load_state_dict(self, state: dict) -> None:
        self.first, self.messages = state["first"], list(state["messages"])
