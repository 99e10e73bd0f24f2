"""The interface every policy implements, what it declares, and loading one from a checkpoint.

    policy.spec                           # PolicySpec: what it observes, what it predicts
    policy.reset(context)                 # start of an episode
    prediction = policy.predict(obs)      # Observation -> Prediction

A policy is a ``_target_`` in ``conf/policy/`` (the registry: ``policy=mtpi|oracle|...``) whose
class carries a ``spec``. The evaluator renders what ``spec.observes`` lists and executes what
``spec.predicts`` names; the training pipeline loads the data the spec needs and refuses
embodiments outside ``spec.learns_from``. Learned policies also implement
``compute_loss(batch, progress)`` for the trainer and keep their normalisers in their state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from mtpi.core.schema import CameraParams

# What an Observation can carry: images of the calibrated third-person views, their current
# keypoints, the wrist camera image, proprioception (``mtpi.data.actions.proprio_vector``).
OBSERVATIONS = ("views", "keypoints", "wrist", "proprio")
# tracks: (V, H, K, 2) pixels + grasp per view, executed through triangulation and a rigid fit;
# actions: (N, 7) end-effector deltas + gripper per stored frame (``mtpi.data.actions``).
PREDICTIONS = ("tracks", "actions")


@dataclass(frozen=True)
class PolicySpec:
    """What a policy needs from the evaluator and the data, and what it returns."""

    observes: tuple[str, ...] = ("views", "keypoints")  # of OBSERVATIONS
    predicts: str = "tracks"  # of PREDICTIONS
    learns_from: tuple[str, ...] = ("robot", "human")  # embodiments whose demos it trains on
    obs_horizon: int = 1  # observations per prediction: the current one and obs_horizon - 1
    # earlier ones, one stored frame (steps_per_track_step control steps) apart

    def __post_init__(self):
        unknown = [o for o in self.observes if o not in OBSERVATIONS]
        if unknown or self.predicts not in PREDICTIONS or self.obs_horizon < 1:
            raise ValueError(
                f"PolicySpec: observes {list(self.observes)} (known: {list(OBSERVATIONS)}), "
                f"predicts {self.predicts!r} (known: {list(PREDICTIONS)}), obs_horizon "
                f"{self.obs_horizon} (>= 1)"
            )


@dataclass
class EpisodeContext:
    """What the evaluator knows at the start of an episode (the oracle uses the scene seed)."""

    task: str
    seed: int
    task_options: dict = field(default_factory=dict)


@dataclass
class Observation:
    """One moment of an episode, with what the policy's spec asks for (the rest None)."""

    images: np.ndarray | None  # (V, H, W, 3) uint8, top-down (None unless spec.observes views)
    keypoints: np.ndarray | None  # (V, K, 2) float32 pixels, current keypoints of each view
    cameras: list[CameraParams]  # calibration of each view (for the oracle and control only)
    step: int  # control steps since the episode started
    wrist: np.ndarray | None = None  # (H, W, 3) uint8 wrist camera image
    proprio: np.ndarray | None = None  # (11,) float32, see mtpi.data.actions
    history: tuple[Observation, ...] = ()  # the spec's obs_horizon - 1 earlier ones, oldest first


@dataclass
class Prediction:
    """What a policy returns: tracks and grasps (``predicts="tracks"``) or an action chunk."""

    tracks: np.ndarray | None = None  # (V, H, K, 2) float pixels of future keypoints, t+1..t+H
    grasp: np.ndarray | None = None  # (V, H) in [0, 1]
    actions: np.ndarray | None = None  # (N, 7) eef deltas + gripper, one per frame from now
    execute: int | None = None  # of the N actions, how many to execute (None: all)


class Policy(Protocol):
    spec: PolicySpec

    def reset(self, context: EpisodeContext) -> None: ...

    def predict(self, obs: Observation) -> Prediction: ...


def load_policy(path: str):
    """Rebuild the policy stored in a checkpoint (config + weights), in eval mode. Only a
    registered policy is built (``mtpi.policies.registry``); reading builds no other object."""
    from mtpi.core.checkpoint import read_checkpoint
    from mtpi.policies.registry import build_policy

    ckpt = read_checkpoint(path)
    policy = build_policy(ckpt["policy_config"], f"checkpoint {path}")
    policy.load_state_dict(ckpt["state_dict"])
    if hasattr(policy, "eval"):
        policy.eval()
    return policy
