"""Image-embedding alignment losses between human and robot samples (paper, "Image
Representation Alignment").

``KLAlignment``: KL divergence between diagonal Gaussians fitted to the human and the robot
embeddings of a batch (as in MimicPlay); 0 when both sets have the same statistics.
``DomainAdversarial``: a domain classifier behind a gradient-reversal layer (Ganin & Lempitsky);
the reversal strength follows the DANN schedule ``2 / (1 + exp(-10 p)) - 1`` of training
progress ``p`` in [0, 1], which the trainer must pass (the released code never did: defect 5).
Each module returns an unweighted loss; the policy applies its configured weight once.
"""

from __future__ import annotations

import math

import torch
from torch import nn


def dann_lambda(progress: float, gamma: float = 10.0) -> float:
    """The DANN schedule: 0 at the start of training, -> 1 at the end."""
    p = min(max(float(progress), 0.0), 1.0)
    return 2.0 / (1.0 + math.exp(-gamma * p)) - 1.0


class _GradReverse(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, lam):
        ctx.lam = lam
        return x.view_as(x)

    @staticmethod
    def backward(ctx, grad):
        return -ctx.lam * grad, None


def grad_reverse(x: torch.Tensor, lam: float = 1.0) -> torch.Tensor:
    """Identity forward; multiplies the gradient by ``-lam`` backward."""
    return _GradReverse.apply(x, lam)


def gaussian_kl(a: torch.Tensor, b: torch.Tensor, eps: float = 1e-5) -> torch.Tensor:
    """KL(N_a || N_b) of diagonal Gaussians fitted to (N, F) and (M, F) features, mean over F."""
    mu_a, mu_b = a.mean(0), b.mean(0)
    var_a, var_b = a.var(0, unbiased=False) + eps, b.var(0, unbiased=False) + eps
    kl = 0.5 * (torch.log(var_b / var_a) + (var_a + (mu_a - mu_b) ** 2) / var_b - 1.0)
    return kl.mean()


class KLAlignment(nn.Module):
    """KL between the human and robot feature distributions of a batch (0 if one side is absent)."""

    def forward(
        self, features: torch.Tensor, is_human: torch.Tensor, progress: float = 0.0
    ) -> torch.Tensor:
        h, r = features[is_human], features[~is_human]
        if len(h) < 2 or len(r) < 2:
            return features.sum() * 0.0
        return gaussian_kl(h, r)


class DomainAdversarial(nn.Module):
    """Binary human/robot classifier on gradient-reversed features; returns its BCE loss."""

    def __init__(self, feature_dim: int, hidden: int = 256, gamma: float = 10.0):
        super().__init__()
        self.gamma = gamma
        self.classifier = nn.Sequential(
            nn.Linear(feature_dim, hidden), nn.ReLU(), nn.Linear(hidden, 1)
        )
        self.last_lambda = 0.0

    def forward(
        self, features: torch.Tensor, is_human: torch.Tensor, progress: float
    ) -> torch.Tensor:
        self.last_lambda = dann_lambda(progress, self.gamma)
        logits = self.classifier(grad_reverse(features, self.last_lambda)).squeeze(-1)
        return nn.functional.binary_cross_entropy_with_logits(logits, is_human.float())
