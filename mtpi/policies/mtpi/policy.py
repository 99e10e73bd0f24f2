"""MT-π: image + current keypoints of one view -> future keypoint offsets and grasp for H steps.

A composition of parts (``mtpi.models``), each chosen by ``_target_`` in the config:

    image (B, 3, S, S) ─ encoder ─ MLP ─► feature f (B, F) ──┐
    keypoints (B, K, 2) px ─ retargeter (frozen) ─ /S ───────┴► cond (B, F + 2K)
    noisy action (B, H, 2K + 1) ─ backbone(·, t, cond) ─► predicted noise

The action of step h is the K offsets from the current keypoints, scaled to [-1, 1] by a
normaliser fitted on the training data (``fit_normaliser``) and stored in the policy's state,
plus the grasp in [-1, 1]. Training uses diffusers' DDPM noise schedule; ``predict`` runs DDIM
with ``num_inference_steps``. Alignment losses (``kl``, ``da``) act on f (never on the keypoints) with their weights applied
once (the KL weight optionally ramped up over the first ``kl_warmup`` of training); the DA
reversal strength follows training progress passed by the trainer. ``compute_loss`` also reports
``feature_std`` (mean per-dimension std of f over the batch) and the domain classifier's
accuracy ``da_acc``; ``loss_terms`` / ``probe_parameters`` let the trainer measure each term's
gradient norm on the encoder. ``predict`` resizes camera frames with the training windows' own
resize (``data/images.py``), so closed loop feeds the encoder what training fed it.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from mtpi.core.schema import EMBODIMENT_ID, NUM_KEYPOINTS
from mtpi.data.images import keypoint_scale, resize_frames
from mtpi.models.alignment import DomainAdversarial, KLAlignment
from mtpi.models.diffusion import diffusion_loss, diffusion_sample, make_schedulers
from mtpi.models.retargeter import KeypointRetargeter
from mtpi.policies.base import Observation, Prediction
from mtpi.policies.learned import LearnedPolicy
from mtpi.policies.mtpi.config import SPEC, MTPiConfig
from mtpi.policies.observations import Normaliser

# the offset normaliser's buffers in a state dict: their names from before it was a Normaliser
OFFSET_KEYS = {"offset_norm.shift": "offset_centre", "offset_norm.scale": "offset_half_range"}


def _offset_keys_saved(module, state: dict, prefix: str, local_metadata) -> None:
    """``state_dict`` post-hook: the offset normaliser's entries under their stored names."""
    for now, stored in OFFSET_KEYS.items():
        state[prefix + stored] = state.pop(prefix + now)


def _offset_keys_loaded(module, state: dict, prefix: str, *_) -> None:
    """``load_state_dict`` pre-hook: stored names back to the offset normaliser's."""
    for now, stored in OFFSET_KEYS.items():
        if prefix + stored in state:
            state[prefix + now] = state.pop(prefix + stored)


class MTPiPolicy(LearnedPolicy):
    """Args:
    encoder: an image encoder module with ``out_dim``.
    backbone: a callable ``(input_dim, cond_dim) -> module`` (a ``_partial_`` config).
    horizon: H predicted steps; num_keypoints: K; image_size: S (pixels of the input images).
    retargeter: a trained ``KeypointRetargeter`` (frozen) or None (``retarget=off``).
    kl_weight, da_weight: weights of the alignment losses (0 = off).
    kl_statistic: ``pooled`` (per-dimension batch statistics) or ``per_sample`` (the authors').
    kl_noise_floor: align only beyond the KL that chance gives at this batch size (see
    ``models/alignment.py``).
    feature_norm: end the feature head with a LayerNorm (no affine), so f has unit scale per
    sample whatever the alignment terms do upstream. Off by default: on lift at the
    quickstart scale it slowed learning under alignment, and at the default DA weight the raw
    features do not inflate.
    kl_warmup: fraction of training over which the KL weight ramps linearly from 0 (0 = none).
    prediction_type: what the backbone predicts, ``epsilon`` (the paper's) or ``sample`` (x0).
    """

    spec = SPEC
    embeds_images = True

    def __init__(
        self,
        encoder: nn.Module,
        backbone,
        horizon: int = MTPiConfig.horizon,
        num_keypoints: int = NUM_KEYPOINTS,
        image_size: int = MTPiConfig.image_size,
        feature_dim: int = MTPiConfig.feature_dim,
        num_train_timesteps: int = MTPiConfig.num_train_timesteps,
        num_inference_steps: int = MTPiConfig.num_inference_steps,
        retargeter: KeypointRetargeter | None = None,
        kl_weight: float = MTPiConfig.kl_weight,
        da_weight: float = MTPiConfig.da_weight,
        kl_statistic: str = MTPiConfig.kl_statistic,
        kl_noise_floor: bool = MTPiConfig.kl_noise_floor,
        kl_warmup: float = MTPiConfig.kl_warmup,
        feature_norm: bool = MTPiConfig.feature_norm,
        prediction_type: str = MTPiConfig.prediction_type,
    ):
        super().__init__()
        self.horizon, self.K, self.image_size = horizon, num_keypoints, image_size
        self.action_dim = 2 * num_keypoints + 1
        self.encoder = encoder
        self.compress = nn.Sequential(
            nn.Linear(encoder.out_dim, feature_dim),
            nn.Mish(),
            nn.Linear(feature_dim, feature_dim),
            *([nn.LayerNorm(feature_dim, elementwise_affine=False)] if feature_norm else []),
        )
        self.backbone = backbone(
            input_dim=self.action_dim, cond_dim=feature_dim + 2 * num_keypoints
        )
        # one forward now, so a horizon the backbone cannot take fails at construction (the U-Net
        # says why itself: a ValueError); eval mode draws no random numbers (no dropout)
        try:
            with torch.no_grad():
                self.backbone.eval()(
                    torch.zeros(1, horizon, self.action_dim),
                    torch.zeros(1, dtype=torch.long),
                    torch.zeros(1, feature_dim + 2 * num_keypoints),
                )
        except RuntimeError as e:  # a shape error from inside another backbone
            raise ValueError(
                f"data.horizon={horizon} does not fit the backbone {type(self.backbone).__name__}: "
                f"{str(e).splitlines()[0][:160]}"
            ) from None
        self.backbone.train()
        self.retargeter = retargeter.freeze() if retargeter is not None else None
        self.kl_weight, self.da_weight, self.kl_warmup = kl_weight, da_weight, kl_warmup
        self.kl = KLAlignment(kl_statistic, noise_floor=kl_noise_floor)
        self.da = DomainAdversarial(feature_dim) if da_weight > 0 else None
        self.train_scheduler, self.infer_scheduler = make_schedulers(
            num_train_timesteps, prediction_type
        )
        self.num_inference_steps = num_inference_steps
        self._generator: torch.Generator | None = None  # seeded per episode by reset()
        # offsets (2K,) px min-max into [-1, 1], a half range of at least 1e-3 px; kept in the
        # state dict under the names checkpoints have always had (OFFSET_KEYS)
        self.offset_norm = Normaliser(2 * num_keypoints, "minmax", min_scale=1e-3)
        self.register_state_dict_post_hook(_offset_keys_saved)
        self.register_load_state_dict_pre_hook(_offset_keys_loaded)

    # ---- normalisation ---------------------------------------------------------------------
    def fit_normaliser(self, offsets: np.ndarray) -> None:
        """Fit on training offsets (N, H, K, 2) pixels (NaN ignored), both embodiments together."""
        self.offset_norm.fit(offsets)

    def embed(self, images: torch.Tensor) -> torch.Tensor:
        """(B, 3, S, S) uint8 or [0, 1] float -> image features f (B, F), what alignment acts on."""
        return self.compress(self.encoder(images))

    def _condition(self, images: torch.Tensor, keypoints: torch.Tensor):
        feats = self.embed(images)
        kp = keypoints if self.retargeter is None else self.retargeter(keypoints)
        kp_n = kp.flatten(1) / self.image_size * 2 - 1
        return feats, torch.cat([feats, kp_n], dim=-1)

    def _encode_actions(self, future, keypoints, grasp):
        off = (future - keypoints[:, None]).flatten(2)  # (B, H, 2K)
        off = self.offset_norm(off)
        return torch.cat([off, grasp[..., None] * 2 - 1], dim=-1)

    def _decode_actions(self, x, keypoints):
        off = self.offset_norm.inverse(x[..., : 2 * self.K])
        tracks = keypoints[:, None] + off.unflatten(-1, (self.K, 2))
        return tracks, ((x[..., -1] + 1) / 2).clamp(0, 1)

    # ---- training --------------------------------------------------------------------------
    def compute_loss(
        self, batch: dict[str, torch.Tensor], progress: float = 0.0
    ) -> dict[str, torch.Tensor]:
        """Diffusion loss on masked offsets and grasp, plus weighted alignment losses."""
        images, kp = batch["image"], batch["keypoints"].float()
        feats, cond = self._condition(images, kp)
        mask = batch["future_mask"].float()  # (B, H, K): NaN future points do not count
        w = torch.cat([mask.repeat_interleave(2, dim=-1), torch.ones_like(mask[..., :1])], dim=-1)
        x0 = self._encode_actions(batch["future"].float(), kp, batch["grasp"].float()) * w
        losses = {"diffusion": diffusion_loss(self.backbone, self.train_scheduler, x0, cond, w)}
        is_human = batch["embodiment"] == EMBODIMENT_ID["human"]
        if self.kl_weight > 0:
            losses["kl"] = self.kl(feats, is_human)
            losses["kl_chance"] = torch.tensor(self.kl.last_chance)  # the KL's noise floor
        if self.da is not None:
            losses["da"] = self.da(feats, is_human, progress)
            losses["da_lambda"] = torch.tensor(self.da.last_lambda)  # logged: the schedule moves
            losses["da_acc"] = torch.tensor(self.da.last_accuracy)  # ~0.5 when aligned
        losses["feature_std"] = feats.detach().std(0).mean()
        losses["total"] = sum(self.loss_terms(losses, progress).values())
        return losses

    def loss_terms(self, losses: dict, progress: float) -> dict[str, torch.Tensor]:
        """The weighted terms whose sum is the total loss (the trainer probes each's gradient)."""
        terms = {"diffusion": losses["diffusion"]}
        if "kl" in losses:
            ramp = min(1.0, progress / self.kl_warmup) if self.kl_warmup > 0 else 1.0
            terms["kl"] = self.kl_weight * ramp * losses["kl"]
        if "da" in losses:
            terms["da"] = self.da_weight * losses["da"]
        return terms

    def probe_parameters(self) -> list[nn.Parameter]:
        """The image encoder's parameters: where the alignment terms compete with diffusion."""
        return [p for p in self.encoder.parameters() if p.requires_grad]

    # ---- inference -------------------------------------------------------------------------
    @torch.no_grad()
    def sample(
        self,
        images: torch.Tensor,
        keypoints: torch.Tensor,
        generator: torch.Generator | None = None,
    ):
        """(N, 3, S, S), (N, K, 2) px -> tracks (N, H, K, 2) px, grasp (N, H) in [0, 1]."""
        keypoints = keypoints.float()
        _, cond = self._condition(images, keypoints)
        shape = (len(images), self.horizon, self.action_dim)
        x = diffusion_sample(
            self.backbone, self.infer_scheduler, shape, cond, self.num_inference_steps, generator
        )
        return self._decode_actions(x, keypoints)

    def reset(self, context) -> None:
        """Start of an episode: the sampling noise is seeded by the scene seed (reproducible)."""
        device = self.offset_norm.shift.device
        self._generator = torch.Generator(device).manual_seed(int(context.seed))

    def predict(self, obs: Observation) -> Prediction:
        """Each view is predicted independently (one batch of V samples). Frames are resized to
        S x S uint8 exactly as the training windows are, keypoints scaled with them."""
        device = self.offset_norm.shift.device
        scale = keypoint_scale(*obs.images.shape[1:3], self.image_size)
        frames = resize_frames(obs.images, self.image_size)
        images = torch.as_tensor(np.ascontiguousarray(frames.transpose(0, 3, 1, 2)), device=device)
        kp = torch.as_tensor(obs.keypoints * scale, device=device)
        tracks, grasp = self.sample(images, kp, self._generator)
        return Prediction(tracks=tracks.cpu().numpy() / scale, grasp=grasp.cpu().numpy())
