"""Diffusion Policy (Chi et al. 2023) on end-effector deltas: the paper's baseline.

As in its reference implementation (real-stanford/diffusion_policy, LeRobot's
``policies/diffusion``): one image encoder per camera (ResNet-18 with GroupNorm and a spatial
softmax at paper size), the features of ``obs_horizon`` observations and their proprioception
concatenated into one global condition of a FiLM ``ConditionalUnet1D`` that denoises a chunk of
``horizon`` actions; ``n_action_steps`` of them are executed before predicting again. Actions
and proprioception are min-max normalised to [-1, 1] with statistics kept in the state dict.
The denoiser, schedulers and sampling loop are MT-π's (``models/diffusion.py``).

Actions (``mtpi.data.actions``): (H, 7) per stored frame, pose delta + gripper, starting at the
current frame; the policy returns the first ``n_action_steps``, all executed.
"""

from __future__ import annotations

import torch

from mtpi.core.schema import ACTION_DIM, PROPRIO_DIM
from mtpi.models.diffusion import diffusion_loss, diffusion_sample, make_schedulers
from mtpi.policies.action_policy import ActionPolicy
from mtpi.policies.diffusion_policy.config import SPEC, DiffusionPolicyConfig


class DiffusionPolicy(ActionPolicy):
    """Args:
    encoder: a zero-argument factory of an image encoder with ``out_dim`` (a ``_partial_``
        config), called once per camera.
    backbone: ``(input_dim, cond_dim) -> module`` (a ``_partial_`` config), MT-π's U-Net.
    cameras: stored views the policy sees (``cam_wrist`` is the wrist camera).
    obs_horizon: observations per prediction (2 in the paper); horizon: predicted actions (16);
    n_action_steps: actions executed per prediction (8).
    image_size: S, pixels of the encoder's input images.
    """

    spec = SPEC

    def __init__(
        self,
        encoder,
        backbone,
        cameras: tuple[str, ...] = DiffusionPolicyConfig.cameras,
        obs_horizon: int = DiffusionPolicyConfig.obs_horizon,
        horizon: int = DiffusionPolicyConfig.horizon,
        n_action_steps: int = DiffusionPolicyConfig.n_action_steps,
        image_size: int = DiffusionPolicyConfig.image_size,
        num_train_timesteps: int = DiffusionPolicyConfig.num_train_timesteps,
        num_inference_steps: int = DiffusionPolicyConfig.num_inference_steps,
        prediction_type: str = DiffusionPolicyConfig.prediction_type,
    ):
        super().__init__(
            encoder,
            cameras,
            obs_horizon=obs_horizon,
            n_action_steps=n_action_steps,
            chunk=horizon,
            chunk_name="horizon",
            image_size=image_size,
            norm="minmax",
        )
        self.obs_horizon, self.horizon = obs_horizon, horizon
        feat_dim = sum(e.out_dim for e in self.encoders) + PROPRIO_DIM
        self.backbone = backbone(input_dim=ACTION_DIM, cond_dim=obs_horizon * feat_dim)
        self.train_scheduler, self.infer_scheduler = make_schedulers(
            num_train_timesteps, prediction_type
        )
        self.num_inference_steps = num_inference_steps

    def _condition(self, images: torch.Tensor, proprio: torch.Tensor) -> torch.Tensor:
        """images (B, T, N, 3, S, S) uint8 or [0, 1] float, proprio (B, T, 11) -> (B, C)."""
        b, t = images.shape[:2]
        feats = [
            enc(images[:, :, i].flatten(0, 1)).view(b, t, -1) for i, enc in enumerate(self.encoders)
        ]
        feats.append(self.proprio_norm(proprio.float()))
        return torch.cat(feats, dim=-1).flatten(1)

    def compute_loss(self, batch: dict[str, torch.Tensor], progress: float = 0.0) -> dict:
        """Denoising loss on the normalised action chunk (padded steps count, as in DP)."""
        cond = self._condition(batch["images"], batch["proprio"])
        x0 = self.action_norm(batch["actions"].float())
        loss = diffusion_loss(self.backbone, self.train_scheduler, x0, cond)
        return {"diffusion": loss, "total": loss}

    @torch.no_grad()
    def sample_actions(self, images, proprio, generator=None) -> torch.Tensor:
        """(B, T, N, 3, S, S), (B, T, 11) -> (B, H, 7) actions (the whole predicted chunk)."""
        cond = self._condition(images, proprio)
        x = diffusion_sample(
            self.backbone,
            self.infer_scheduler,
            (len(cond), self.horizon, ACTION_DIM),
            cond,
            self.num_inference_steps,
            generator,
        )
        return self.action_norm.inverse(x)
