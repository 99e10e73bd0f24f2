"""What the action policies (Diffusion Policy, ACT) share: their cameras, one image encoder per
camera, normalised actions and proprioception, and the closed-loop step.

    policy.fit_normaliser(actions, proprio)  # (N, 7), (N, 11): the normalisers' statistics
    policy.reset(context)                    # the sampling noise seeded by the scene seed
    prediction = policy.predict(obs)         # sample_actions on the stacked observations, then
                                             # execute: the first n_action_steps of the chunk

A subclass builds its head after ``super().__init__`` and implements ``compute_loss`` and
``sample_actions``; ``execute`` is where it departs from plain chunking (ACT's ensembling).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch
from torch import nn

from mtpi.core.schema import ACTION_DIM, PROPRIO_DIM, WRIST_VIEW
from mtpi.policies.base import Observation, Prediction
from mtpi.policies.learned import LearnedPolicy
from mtpi.policies.observations import Normaliser, stack_observations


class ActionPolicy(LearnedPolicy):
    """Args:
    encoder: a zero-argument factory of an image encoder (a ``_partial_`` config), called once
        per camera (``self.encoders``, in the order of ``cameras``).
    cameras: stored views the policy sees (``cam_wrist`` is the wrist camera).
    obs_horizon: observations per prediction; n_action_steps: actions executed per prediction,
        in 1..``chunk`` (the predicted actions, named ``chunk_name`` in the error).
    image_size: S, pixels of the encoder's input images.
    norm: the normalisers' mode (``observations.Normaliser``: ``minmax`` or ``meanstd``).
    """

    def __init__(
        self,
        encoder,
        cameras: tuple[str, ...],
        obs_horizon: int,
        n_action_steps: int,
        chunk: int,
        chunk_name: str,
        image_size: int,
        norm: str,
    ):
        super().__init__()
        if not 1 <= n_action_steps <= chunk:
            raise ValueError(
                f"n_action_steps must be in 1..{chunk_name}={chunk}, got {n_action_steps}"
            )
        self.cameras, self.image_size = tuple(cameras), image_size
        self.n_action_steps = n_action_steps
        wrist = WRIST_VIEW in self.cameras
        self.spec = replace(
            type(self).spec,
            observes=("views", "proprio", *(("wrist",) if wrist else ())),
            obs_horizon=obs_horizon,
        )
        self.encoders = nn.ModuleList(encoder() for _ in self.cameras)
        self.action_norm = Normaliser(ACTION_DIM, norm)
        self.proprio_norm = Normaliser(PROPRIO_DIM, norm)
        self._generator: torch.Generator | None = None

    def fit_normaliser(self, actions: np.ndarray, proprio: np.ndarray) -> None:
        """Statistics of the training actions (N, 7) and proprioception (N, 11)."""
        self.action_norm.fit(actions)
        self.proprio_norm.fit(proprio)

    def reset(self, context) -> None:
        """Start of an episode: the sampling noise is seeded by the scene seed (reproducible)."""
        device = self.action_norm.shift.device
        self._generator = torch.Generator(device).manual_seed(int(context.seed))

    def predict(self, obs: Observation) -> Prediction:
        """The chunk ``sample_actions`` predicts from the stacked observations, executed."""
        images, proprio = stack_observations(obs, self.cameras, self.image_size)
        device = self.action_norm.shift.device
        chunk = self.sample_actions(
            images[None].to(device), proprio[None].to(device), self._generator
        )
        return self.execute(chunk[0])

    def execute(self, chunk: torch.Tensor) -> Prediction:
        """A predicted chunk (H, 7) -> its first ``n_action_steps``, all executed."""
        # only the executed frames: handing the rest to the controller as look-ahead (as MT-π's
        # tracks are) lowers DP's success (docs/policies.md, "Baselines")
        return Prediction(actions=chunk[: self.n_action_steps].cpu().numpy())
