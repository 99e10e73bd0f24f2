"""Image-embedding alignment losses between human and robot samples (paper, "Image
Representation Alignment"). Both act on the image features f (B, F) only, never on the
keypoint condition, and return an unweighted loss; the policy applies its weight once.

``KLAlignment``: KL(N_human || N_robot) between diagonal Gaussians fitted to the two domains'
features of a batch (as in MimicPlay), computed on features standardised with the *pooled*
batch statistics of each dimension. So the loss is invariant to any common scaling of the
features (shrinking them towards a constant lowers nothing: the collapse the absolute-eps
version had, see ``gaussian_kl``), and the within-domain variances get a floor relative to the
pooled variance, which bounds the loss and its gradients when one domain is nearly constant.
``statistic="per_sample"`` is the authors' released variant: per sample, the mean / variance
across its coordinates, human sample i paired with robot sample i (on the same standardised
features). With ``noise_floor=True`` (default) the loss is ``relu(KL(human, robot) - KL(A, B))``
where A, B split the batch in two halves holding half of each domain (every other sample of
each): the KL two samples of one distribution reach by chance at this batch size (detached).
A sample KL of 16 vs 16 samples cannot be driven below that floor without making the features
blind to what varies between samples (docs/policies.md gives the measurement).

Both also make the *size* of their gradient on the features independent of the feature scale
(``scale_gradient``): a scale-free loss has gradients ~ 1/scale, so on the small features of an initialised encoder
its gradient would dwarf the diffusion gradient, fill AdamW's second moments and starve the
task's updates. The loss values are unchanged; the gradient reaching the features is
multiplied by their (detached) scale.

``DomainAdversarial``: a human/robot classifier behind a gradient-reversal layer (Ganin &
Lempitsky) on LayerNorm'ed features, so the encoder cannot win the adversarial game by inflating
the feature scale; the reversal strength follows the DANN schedule ``2 / (1 + exp(-10 p)) - 1``
of training progress ``p`` in [0, 1], which the trainer passes (the authors' released code never
did). Its batch accuracy is kept (``last_accuracy``): ~0.5 when the features are aligned.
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


def scale_gradient(x: torch.Tensor, scale: torch.Tensor) -> torch.Tensor:
    """Identity forward; the gradient reaching ``x`` is multiplied by ``scale`` (detached; a
    tensor broadcasting against ``x``)."""
    return x.detach() + scale.detach() * (x - x.detach())


def standardise(features: torch.Tensor, rel_eps: float = 1e-3) -> torch.Tensor:
    """(N, F) -> (N, F) with zero mean and unit variance per dimension over the batch.

    The variance is floored at ``rel_eps`` times the mean variance over dimensions (a relative
    floor: a dimension far quieter than the rest is not blown up), so the result is invariant to
    a common scaling of all features."""
    mu = features.mean(0)
    var = features.var(0, unbiased=False)
    floor = rel_eps * var.mean() + 1e-20
    return (features - mu) / torch.sqrt(var + floor)


def _diagonal_kl(mu_a, var_a, mu_b, var_b) -> torch.Tensor:
    """KL(N(mu_a, var_a) || N(mu_b, var_b)) elementwise, averaged."""
    kl = 0.5 * (torch.log(var_b / var_a) + (var_a + (mu_a - mu_b) ** 2) / var_b - 1.0)
    return kl.mean()


def gaussian_kl(a: torch.Tensor, b: torch.Tensor, var_floor: float = 0.1) -> torch.Tensor:
    """KL(N_a || N_b) of diagonal Gaussians fitted to (N, F) and (M, F) features, mean over F.

    ``var_floor`` is added to both variances (on standardised features it is relative to the
    pooled variance). The former version used only an absolute eps on raw features: its value
    then depended on the feature scale and its gradients grew like 1/var, so shrinking the
    features to a constant was the easy way to reduce it."""
    var_a, var_b = a.var(0, unbiased=False) + var_floor, b.var(0, unbiased=False) + var_floor
    return _diagonal_kl(a.mean(0), var_a, b.mean(0), var_b)


def per_sample_kl(a: torch.Tensor, b: torch.Tensor, var_floor: float = 0.1) -> torch.Tensor:
    """The authors' statistic: each sample's mean / variance across its F coordinates, the KL of
    human sample i against robot sample i (the first min(N, M) of each), mean over pairs."""
    n = min(len(a), len(b))
    a, b = a[:n], b[:n]
    var_a, var_b = a.var(1, unbiased=False) + var_floor, b.var(1, unbiased=False) + var_floor
    return _diagonal_kl(a.mean(1), var_a, b.mean(1), var_b)


class KLAlignment(nn.Module):
    """KL between the human and robot feature distributions of a batch (0 if one side has
    fewer than 4 samples: the chance halves need 2 of each). ``statistic``: ``pooled`` (per dimension over the batch, default)
    or ``per_sample`` (the authors'); both on features standardised with pooled statistics."""

    def __init__(self, statistic: str = "pooled", var_floor: float = 0.1, noise_floor: bool = True):
        super().__init__()
        if statistic not in ("pooled", "per_sample"):
            raise ValueError(f"KL statistic must be pooled or per_sample, got {statistic!r}")
        self.statistic, self.var_floor, self.noise_floor = statistic, var_floor, noise_floor
        self.last_chance = float("nan")  # the chance-level KL of the last batch (logged)

    def _kl(self, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        if self.statistic == "per_sample":
            return per_sample_kl(a, b, self.var_floor)
        return gaussian_kl(a, b, self.var_floor)

    def forward(
        self, features: torch.Tensor, is_human: torch.Tensor, progress: float = 0.0
    ) -> torch.Tensor:
        if int(is_human.sum()) < 4 or int((~is_human).sum()) < 4:
            return features.sum() * 0.0
        scale = features.detach().std(0).mean()  # the gradient then does not grow as 1/scale
        z = standardise(scale_gradient(features, scale))
        h, r = z[is_human], z[~is_human]
        kl = self._kl(h, r)
        if not self.noise_floor:
            return kl
        with torch.no_grad():  # two halves of one mixed distribution: what chance gives
            chance = self._kl(torch.cat([h[0::2], r[0::2]]), torch.cat([h[1::2], r[1::2]]))
        self.last_chance = float(chance)
        return torch.relu(kl - chance)


class DomainAdversarial(nn.Module):
    """Binary human/robot classifier on gradient-reversed, LayerNorm'ed features; returns its
    BCE loss and keeps its batch accuracy in ``last_accuracy``."""

    def __init__(self, feature_dim: int, hidden: int = 256, gamma: float = 10.0):
        super().__init__()
        self.gamma = gamma
        self.classifier = nn.Sequential(
            nn.LayerNorm(feature_dim, eps=1e-12, elementwise_affine=False),  # ~no absolute scale
            nn.Linear(feature_dim, hidden),
            nn.ReLU(),
            nn.Linear(hidden, 1),
        )
        self.last_lambda = 0.0
        self.last_accuracy = float("nan")

    def forward(
        self, features: torch.Tensor, is_human: torch.Tensor, progress: float
    ) -> torch.Tensor:
        self.last_lambda = dann_lambda(progress, self.gamma)
        # LayerNorm divides by each sample's std over its coordinates; give that back to the
        # gradient, so its size does not depend on the feature scale
        scale = features.detach().std(1, keepdim=True)
        reversed_ = grad_reverse(scale_gradient(features, scale), self.last_lambda)
        logits = self.classifier(reversed_).squeeze(-1)
        self.last_accuracy = float(((logits > 0) == is_human).float().mean())
        return nn.functional.binary_cross_entropy_with_logits(logits, is_human.float())
