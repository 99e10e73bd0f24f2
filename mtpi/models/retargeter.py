"""Keypoint retargeting network (paper, "Keypoint Retargeting Network").

An MLP trained on human keypoints to undo uniform noise added to every point but the anchor;
frozen afterwards and applied to the conditioning keypoints of both embodiments, so robot
keypoints are moved towards human-hand spacing while human keypoints pass nearly unchanged.

Unlike the authors' released code, the noise is symmetric, ``U(-noise_px, noise_px)`` in
pixels, added *before* any normalisation; the network sees keypoints relative to the anchor,
divided by a fixed ``scale_px`` (no data-dependent offset), at training and at policy time alike.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from mtpi.core.schema import NUM_KEYPOINTS
from mtpi.models.config import RetargetConfig


class KeypointRetargeter(nn.Module):
    """(B, K, 2) pixels -> (B, K, 2) pixels; the anchor (index 0) is returned unchanged."""

    def __init__(
        self, num_keypoints: int = NUM_KEYPOINTS, hidden: int = 128, scale_px: float = 32.0
    ):
        super().__init__()
        self.num_keypoints, self.scale_px = num_keypoints, scale_px
        d = 2 * (num_keypoints - 1)
        self.mlp = nn.Sequential(nn.Linear(d, hidden), nn.Tanh(), nn.Linear(hidden, d))
        nn.init.zeros_(self.mlp[-1].weight)  # with the residual below, untrained = identity
        nn.init.zeros_(self.mlp[-1].bias)

    def forward(self, kp: torch.Tensor) -> torch.Tensor:
        anchor = kp[..., :1, :]
        rel = (kp[..., 1:, :] - anchor) / self.scale_px
        flat = rel.flatten(-2)
        out = flat + self.mlp(flat)  # residual
        return torch.cat(
            [anchor, anchor + out.unflatten(-1, rel.shape[-2:]) * self.scale_px], dim=-2
        )

    def freeze(self) -> KeypointRetargeter:
        self.eval()
        for p in self.parameters():
            p.requires_grad_(False)
        return self


def add_noise(kp: torch.Tensor, noise_px: float, generator: torch.Generator) -> torch.Tensor:
    """Uniform noise in [-noise_px, noise_px] on every keypoint but the anchor (pixels)."""
    noise = (torch.rand(kp.shape, generator=generator, dtype=kp.dtype) * 2 - 1) * noise_px
    noise[..., 0, :] = 0.0
    return kp + noise


def train_retargeter(
    human_kp: np.ndarray,
    episodes: np.ndarray,
    cfg: RetargetConfig,
    model: KeypointRetargeter | None = None,
    seed: int = 0,
):
    """Train on human keypoints (N, K, 2) pixels of frames from ``episodes`` (N,) (frames with
    NaN are skipped); a seeded ``val_fraction`` of the episodes (at least one) is held out whole,
    since frames of one episode are near-duplicates.

    Returns the frozen model and metrics in pixels on the held-out episodes: ``val_noisy_px``
    (mean error of the noisy input), ``val_denoised_px`` (after the network), ``val_clean_px``
    (how far it moves clean keypoints: ~0 means identity on human data), ``val_episodes``.
    """
    kp = np.asarray(human_kp, dtype=np.float32)
    ok = np.isfinite(kp).all(axis=(1, 2))
    kp, episodes = kp[ok], np.asarray(episodes)[ok]
    ids = np.unique(episodes)
    if len(kp) < 10 or len(ids) < 2:
        raise ValueError(
            f"need >= 10 fully tracked human frames from >= 2 episodes, got {len(kp)} from {len(ids)}"
        )
    g = torch.Generator().manual_seed(seed)
    n_val = min(len(ids) - 1, max(1, round(cfg.val_fraction * len(ids))))
    val_ids = ids[torch.randperm(len(ids), generator=g)[:n_val].numpy()]
    held = np.isin(episodes, val_ids)
    val, train = torch.from_numpy(kp[held]), torch.from_numpy(kp[~held])
    torch.manual_seed(seed)
    model = model or KeypointRetargeter(num_keypoints=kp.shape[1])
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    for _ in range(cfg.epochs):
        order = torch.randperm(len(train), generator=g)
        for i in range(0, len(train), cfg.batch_size):
            clean = train[order[i : i + cfg.batch_size]]
            loss = nn.functional.mse_loss(model(add_noise(clean, cfg.noise_px, g)), clean)
            opt.zero_grad()
            loss.backward()
            opt.step()
    model.freeze()
    with torch.no_grad():
        noisy = add_noise(val, cfg.noise_px, torch.Generator().manual_seed(seed + 1))
        metrics = {
            "val_noisy_px": _mean_px(noisy, val),
            "val_denoised_px": _mean_px(model(noisy), val),
            "val_clean_px": _mean_px(model(val), val),
            "val_episodes": len(val_ids),
        }
    return model, metrics


def _mean_px(a: torch.Tensor, b: torch.Tensor) -> float:
    """Mean point distance (pixels) over the non-anchor keypoints."""
    return float(torch.linalg.vector_norm(a[..., 1:, :] - b[..., 1:, :], dim=-1).mean())


def spacing(kp: np.ndarray | torch.Tensor) -> np.ndarray:
    """(N, K, 2) -> (N, K-1) distances of each keypoint from the anchor, pixels."""
    kp = torch.as_tensor(kp)
    return torch.linalg.vector_norm(kp[..., 1:, :] - kp[..., :1, :], dim=-1).numpy()
