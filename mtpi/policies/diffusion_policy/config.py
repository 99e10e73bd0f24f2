"""What DiffusionPolicy declares to the framework (``mtpi.policies.base.PolicySpec``) and its
settings with their defaults (``DiffusionPolicyConfig``: ``conf/policy/dp.yaml`` starts from it,
the constructor's defaults read it)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from mtpi.core.schema import IMAGE_VIEWS
from mtpi.policies.base import PolicySpec

# robot actions, no human demos; an instance adds the wrist view when it has cam_wrist
SPEC = PolicySpec(
    label="DP", observes=("views", "proprio"), predicts="actions", learns_from=("robot",)
)


@dataclass
class DiffusionPolicyConfig:
    """``policy=dp``: DiffusionPolicy's arguments and their defaults, the paper's sizes (GPU).
    Values ``Any``: the constructor's annotations are their types
    (``mtpi.config.POLICY_SCHEMAS``)."""

    # backbone first, encoder last: the order a composed config has them in (conf/train.yaml
    # merges the backbone group before the policy, the encoder group after)
    backbone: Any = MISSING  # the backbone group's choice (the paper's: unet1d)
    _target_: Any = MISSING  # the class, named in conf/policy/dp.yaml (the registry reads it)
    cameras: Any = IMAGE_VIEWS  # two views + wrist
    obs_horizon: Any = 2  # observations (images + proprioception) per prediction
    horizon: Any = 16  # actions denoised per prediction (conf/policy/dp.yaml: data.horizon)
    n_action_steps: Any = 8  # of them executed
    image_size: Any = 96  # (conf/policy/dp.yaml: data.image_size)
    num_train_timesteps: Any = 100  # DDPM
    num_inference_steps: Any = 16  # DDIM
    prediction_type: Any = "epsilon"  # epsilon | sample
    encoder: Any = MISSING  # the encoder group's choice, partial: built once per camera
