"""What OraclePolicy declares to the framework (``mtpi.policies.base.PolicySpec``) and its
settings with their defaults (``OracleConfig``: ``conf/policy/oracle.yaml`` starts from it, the
constructor's defaults read it)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from omegaconf import MISSING

from mtpi.policies.base import PolicySpec

SPEC = PolicySpec(label="oracle", observes=("keypoints",), predicts="tracks", learns_from=())


@dataclass
class OracleConfig:
    """``policy=oracle``: OraclePolicy's arguments and their defaults. Values ``Any``: the
    constructor's annotations are their types (``mtpi.config.POLICY_SCHEMAS``)."""

    _target_: Any = MISSING  # the class, named in conf/policy/oracle.yaml (the registry reads it)
    horizon: Any = 16  # future track steps
    # control steps per track step (conf/policy/oracle.yaml: the control group's)
    steps_per_track_step: Any = 2
    noise_px: Any = 0.0  # Gaussian noise on the tracks, pixels
    seed: Any = 0
    # the demonstrator execution replayed: robot | matched | natural (conf/style/)
    style: Any = "robot"
    # whose demonstration: robot | human (the hand's, on the robot's keypoints) | human_at_contact
    source: Any = "robot"
