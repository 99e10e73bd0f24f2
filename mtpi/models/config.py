"""The models' typed config (torch-free): the keypoint retargeter's network and training, and
the image-alignment losses."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class RetargetConfig:
    """``retarget=on|off``: the network (a ``_target_`` node, built into the policy) and how it
    is trained on the human keypoints before the policy."""

    enabled: bool = True
    model: Any = field(
        default_factory=lambda: {"_target_": "mtpi.models.retargeter.KeypointRetargeter"}
    )
    noise_px: float = 8.0  # uniform noise U(-n, n) pixels on every point but the anchor
    epochs: int = 300
    batch_size: int = 64
    lr: float = 1e-3
    val_fraction: float = 0.1  # human episodes held out to report the denoising error

    def __post_init__(self):
        if self.epochs < 1 or self.batch_size < 1 or self.lr <= 0:
            raise ValueError(
                f"retarget.epochs and batch_size must be >= 1 and lr > 0, got {self.epochs}, "
                f"{self.batch_size}, {self.lr}"
            )


@dataclass
class LossConfig:
    """``loss=diffusion|kl|da|kl_da``: the image-alignment terms beside the diffusion loss
    (``mtpi.models.alignment``); MT-π's constructor takes its defaults from here."""

    kl_weight: float = 0.0  # loss=kl (the paper's lambda_KL = 1)
    da_weight: float = 0.0  # loss=da
    kl_statistic: str = "pooled"  # pooled (per-dimension batch statistics) | per_sample (authors')
    kl_noise_floor: bool = True  # align only beyond the KL two random halves of a batch reach
    kl_warmup: float = 0.0  # fraction of training over which the KL weight ramps up from 0
