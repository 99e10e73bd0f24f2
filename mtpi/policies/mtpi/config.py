"""What MTPiPolicy declares to the framework (``mtpi.policies.base.PolicySpec``) and its settings
with their defaults (``MTPiConfig``: ``conf/policy/mtpi.yaml`` starts from it, the constructor's
defaults read it)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from mtpi.models.config import LossConfig
from mtpi.policies.base import PolicySpec

SPEC = PolicySpec(label="MT-π", observes=("views", "keypoints"), predicts="tracks")


@dataclass
class MTPiConfig:
    """``policy=mtpi``: MTPiPolicy's arguments and their defaults. Not among them:
    ``num_keypoints`` (K of the episode schema, ``mtpi.core.schema.NUM_KEYPOINTS``) and
    ``retargeter`` (the training pipeline adds ``retarget.model`` when ``retarget=on``). Values
    ``Any``: the constructor's annotations are their types (``mtpi.config.POLICY_SCHEMAS``)."""

    # backbone first, encoder last: the order a composed config has them in (conf/train.yaml
    # merges the backbone group before the policy, the encoder group after)
    backbone: Any = MISSING  # the backbone group's choice, partial
    _target_: Any = MISSING  # the class, named in conf/policy/mtpi.yaml (the registry reads it)
    horizon: Any = 16  # future track steps predicted (conf/policy/mtpi.yaml: data.horizon)
    image_size: Any = 128  # (conf/policy/mtpi.yaml: data.image_size)
    feature_dim: Any = 256  # the image feature the encoder's output is compressed to
    num_train_timesteps: Any = 100  # DDPM
    num_inference_steps: Any = 16  # DDIM
    prediction_type: Any = "epsilon"  # epsilon | sample
    # LayerNorm at the end of the feature head; true cost lift success (dev, kl and da)
    feature_norm: Any = False
    # the image-alignment terms: the loss group's (conf/policy/mtpi.yaml reads them from it)
    kl_weight: Any = LossConfig.kl_weight
    da_weight: Any = LossConfig.da_weight
    kl_statistic: Any = LossConfig.kl_statistic
    kl_noise_floor: Any = LossConfig.kl_noise_floor
    kl_warmup: Any = LossConfig.kl_warmup
    encoder: Any = MISSING  # the encoder group's choice
