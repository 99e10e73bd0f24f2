"""What ACTPolicy declares to the framework (``mtpi.policies.base.PolicySpec``) and its settings
with their defaults (``ACTConfig``: ``conf/policy/act.yaml`` starts from it, the constructor's
defaults read it)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from mtpi.core.schema import IMAGE_VIEWS
from mtpi.policies.base import PolicySpec

# robot actions, no human demos; an instance adds the wrist view when it has cam_wrist
SPEC = PolicySpec(
    label="ACT", observes=("views", "proprio"), predicts="actions", learns_from=("robot",)
)


@dataclass
class ACTConfig:
    """``policy=act``: ACTPolicy's arguments and their defaults, the paper's sizes (GPU). Values
    ``Any``: the constructor's annotations are their types (``mtpi.config.POLICY_SCHEMAS``)."""

    _target_: Any = MISSING  # the class, named in conf/policy/act.yaml (the registry reads it)
    cameras: Any = IMAGE_VIEWS  # two views + wrist
    chunk_size: Any = 16  # actions predicted per query (conf/policy/act.yaml: data.horizon)
    n_action_steps: Any = 8  # of them executed
    image_size: Any = 96  # (conf/policy/act.yaml: data.image_size)
    d_model: Any = 512
    n_heads: Any = 8
    dim_feedforward: Any = 3200
    n_encoder_layers: Any = 4
    n_decoder_layers: Any = 1
    n_vae_layers: Any = 4
    latent_dim: Any = 32
    kl_weight: Any = 10.0
    dropout: Any = 0.1
    attention_dropout: Any = None  # None: dropout (the paper's ACT); 0: none on attention weights
    temporal_ensemble_coeff: Any = None  # 0.01: query every frame, average the chunks (the paper's)
    encoder: Any = MISSING  # the encoder group's choice, partial: built once per camera
