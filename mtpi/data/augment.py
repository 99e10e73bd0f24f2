"""Training-time augmentation of window batches, applied on the training device.

Photometric: per-sample brightness and contrast factors and Gaussian pixel noise (a random slice
of a fixed bank of noise images with a random sign per sample, far cheaper than fresh noise). Geometric
(optional, ``shift_px > 0``): a random integer shift of each image, with its current and future
keypoints moved by the same pixels, so offsets (the policy's targets) are unchanged. Randomness
comes from a generator the trainer seeds per batch, so batches can be prepared in a background
thread and a resumed run sees the same augmentations.
"""

from __future__ import annotations

import torch
from torch.nn import functional

from mtpi.data.config import AugmentConfig


def augment(
    batch: dict[str, torch.Tensor], cfg: AugmentConfig, generator: torch.Generator | None = None
) -> dict[str, torch.Tensor]:
    """Return a copy of ``batch`` with ``image`` as float (B, 3, S, S) in [0, 1], augmented
    (or ``images`` (B, ..., 3, S, S) of an action batch, every image drawn apart; a shift is then a random crop).

    ``generator`` (on the batch's device) makes the draw independent of the global RNG."""
    if "image" not in batch:
        lead = batch["images"].shape[:-3]
        flat = augment({"image": batch["images"].flatten(0, len(lead) - 1)}, cfg, generator)
        return {**batch, "images": flat["image"].view(*lead, *flat["image"].shape[1:])}
    out = dict(batch)
    img = batch["image"]
    scale = 1 / 255.0 if img.dtype == torch.uint8 else 1.0
    if not cfg.enabled:
        out["image"] = img.float() * scale
        return out
    b, dev = len(img), img.device

    def uniform(width: float) -> torch.Tensor:  # (B, 1, 1, 1) factors in 1 +- width
        return 1 + (torch.rand(b, 1, 1, 1, device=dev, generator=generator) * 2 - 1) * width

    # brightness and contrast in one affine pass: ((x - m) * c + m) * br = x * c*br + m*(1-c)*br
    br, con = uniform(cfg.brightness), uniform(cfg.contrast)
    mean = img[:, :, ::4, ::4].float().mean(dim=(1, 2, 3), keepdim=True) * scale
    img = torch.addcmul((mean * (1 - con) * br).expand(b, 1, 1, 1), img.float(), con * br * scale)
    if cfg.noise_std > 0:  # a random slice of a fixed noise bank, with a random sign per sample
        bank = _noise_bank(img.shape, dev)
        start = int(torch.randint(0, len(bank) - b + 1, (1,), device=dev, generator=generator))
        sign = torch.randint(0, 2, (b, 1, 1, 1), device=dev, generator=generator) * 2 - 1
        img.addcmul_(bank[start : start + b], sign.to(img.dtype), value=cfg.noise_std)
    if cfg.shift_px > 0:
        img, shift = _shift(img, cfg.shift_px, generator)
        if "keypoints" in batch:  # a track batch: the points move with the image
            out["keypoints"] = batch["keypoints"] + shift[:, None]
            out["future"] = batch["future"] + shift[:, None, None]
    out["image"] = img.clamp_(0, 1)
    return out


_BANKS: dict = {}


def _noise_bank(shape: torch.Size, device: torch.device) -> torch.Tensor:
    """(4 B, C, H, W) standard Gaussian images, made once per shape and device (fixed seed).

    Drawing fresh noise for every batch cost as much as 7% of a CPU training step."""
    key = (tuple(shape), str(device))
    if key not in _BANKS:
        g = torch.Generator().manual_seed(0)
        _BANKS[key] = torch.randn((4 * shape[0], *shape[1:]), generator=g).to(device)
    return _BANKS[key]


def _shift(
    img: torch.Tensor, max_px: int, generator: torch.Generator | None
) -> tuple[torch.Tensor, torch.Tensor]:
    """Shift each image by an integer (du, dv) in [-max_px, max_px]; edges replicate.

    Returns the shifted images and the shifts (B, 2) pixels (u right, v down)."""
    b, _, h, w = img.shape
    shift = torch.randint(-max_px, max_px + 1, (b, 2), device=img.device, generator=generator)
    padded = functional.pad(img, (max_px,) * 4, mode="replicate")
    out = torch.empty_like(img)
    for i, (du, dv) in enumerate(shift.tolist()):
        top, left = max_px - dv, max_px - du
        out[i] = padded[i, :, top : top + h, left : left + w]
    return out, shift.to(img.dtype)
