"""What the trainer and the training diagnostics need from a policy with weights, and loading
one from a checkpoint.

    policy.fit_normaliser(**policy_data)     # before the first step (the data's normaliser_data)
    losses = policy.compute_loss(batch, progress)   # {"total": ..., <term>: ...}
    policy.loss_terms(losses, progress)      # the weighted terms, for their gradient norms
    policy.embed(images)                     # (B, F) image features (embeds_images only)

A learned policy subclasses ``LearnedPolicy`` (an ``nn.Module`` and a ``Policy``); the base
gives the optional parts their "nothing to report" answers, so the pipeline asks
``policy.embeds_images`` instead of probing for methods.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from mtpi.core.errors import UserError
from mtpi.policies.base import Policy


class LearnedPolicy(nn.Module, Policy):
    """A policy trained by ``mtpi.training.Trainer``; its normalisers live in its state."""

    embeds_images: bool = False  # has ``embed``: the domain and keypoint probes read it

    def fit_normaliser(self, **data: np.ndarray) -> None:
        """Fit the normalisers on the training data (``WindowDataset.normaliser_data()``)."""
        raise NotImplementedError

    def compute_loss(self, batch: dict[str, torch.Tensor], progress: float = 0.0) -> dict:
        """``{"total": loss, ...}`` of one batch (every entry is logged); ``progress`` is the
        fraction of training done."""
        raise NotImplementedError

    def sample_actions(self, images, proprio, generator=None) -> torch.Tensor:
        """Action policies (``spec.predicts == "actions"``): (B, N, 7) chunks of a batch of
        observations, what validation scores; track policies are validated through ``predict``."""
        raise NotImplementedError(f"{type(self).__name__} does not predict actions")

    def embed(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, S, S) images -> (B, F) features, where ``embeds_images``."""
        raise NotImplementedError(f"{type(self).__name__} has no single image embedding")

    def loss_terms(self, losses: dict, progress: float) -> dict[str, torch.Tensor]:
        """The weighted terms whose sum is the loss, for their gradient norms ({}: none)."""
        return {}

    def probe_parameters(self) -> list[nn.Parameter]:
        """Where the loss terms' gradients are measured ([]: nowhere)."""
        return []


def load_policy(path: str) -> LearnedPolicy:
    """Rebuild the policy stored in a checkpoint (config + weights), in eval mode. Only a
    registered policy is built (``mtpi.policies.registry``); reading builds no other object."""
    from mtpi.core.checkpoint import read_checkpoint
    from mtpi.policies.registry import build_policy

    ckpt = read_checkpoint(path)
    policy = build_policy(ckpt["policy_config"], f"checkpoint {path}")
    if not isinstance(policy, LearnedPolicy):
        raise UserError(f"checkpoint {path} names {type(policy).__name__}, which has no weights")
    policy.load_state_dict(ckpt["state_dict"])
    return policy.eval()
