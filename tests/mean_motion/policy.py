"""The smallest learned track policy: each keypoint moves by a learned offset per future step."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from mtpi.data.images import keypoint_scale
from mtpi.policies.base import Observation, Prediction
from mtpi.policies.learned import LearnedPolicy
from tests.mean_motion.config import SPEC


class MeanMotionPolicy(LearnedPolicy):
    """Future keypoints (B, H, K, 2) = current ones + a learned offset per step and keypoint."""

    spec = SPEC

    def __init__(self, horizon: int = 16, num_keypoints: int = 5, image_size: int = 64):
        super().__init__()
        self.image_size = image_size
        self.offset = nn.Parameter(torch.zeros(horizon, num_keypoints, 2))  # image_size pixels
        self.register_buffer("scale", torch.ones(()))

    def fit_normaliser(self, offsets: np.ndarray) -> None:
        self.scale.fill_(float(np.nanstd(offsets)))

    def compute_loss(self, batch, progress: float = 0.0) -> dict:
        moved = batch["keypoints"][:, None] + self.offset * self.scale - batch["future"]
        error = (moved.norm(dim=-1) * batch["future_mask"]).sum() / batch["future_mask"].sum()
        return {"total": error}

    def predict(self, obs: Observation) -> Prediction:
        s = keypoint_scale(*obs.images.shape[1:3], self.image_size)  # images: (V, H, W, 3)
        step = (self.offset * self.scale).detach().numpy() / s
        tracks = obs.keypoints[:, None] + step  # (V, H, K, 2) pixels of the observed images
        return Prediction(tracks=tracks, grasp=np.zeros(tracks.shape[:2]))
