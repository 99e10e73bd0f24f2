"""An emulated hand tracker: exact 2D joint projections in, tracker-like keypoints out.

A real tracker (HaMeR on video) gives 2D joints with per-frame noise, slowly wandering bias
(jitter) and frames where the hand is lost. This reproduces the three, seeded:
``noise_px`` white Gaussian noise, ``jitter_px`` an AR(1) offset per joint with correlation
``jitter_corr`` between frames, and dropped frames (all joints NaN) starting with probability
``drop_prob`` and lasting ``1..drop_len`` frames. Joints outside the image are NaN too.
"""

from __future__ import annotations

import numpy as np

from mtpi.geometry.camera import in_image
from mtpi.sim.config import TrackerConfig


def track(
    uv: np.ndarray, width: int, height: int, cfg: TrackerConfig, rng: np.random.Generator
) -> np.ndarray:
    """``uv`` (T, J, 2) exact pixels -> (T, J, 2) float32 tracked pixels with NaN where lost."""
    T, J, _ = uv.shape
    out = uv.astype(np.float64) + rng.normal(0.0, cfg.noise_px, uv.shape)
    if cfg.jitter_px > 0:
        rho = cfg.jitter_corr
        innov = rng.normal(0.0, cfg.jitter_px * np.sqrt(1 - rho**2), uv.shape)
        offset = np.zeros((J, 2))
        offset[:] = rng.normal(0.0, cfg.jitter_px, (J, 2))
        for t in range(T):  # AR(1) over time; vectorised over joints
            offset = rho * offset + innov[t]
            out[t] += offset
    lost = np.zeros(T, dtype=bool)
    t = 0
    while t < T:
        if rng.random() < cfg.drop_prob:
            n = int(rng.integers(1, cfg.drop_len + 1))
            lost[t : t + n] = True
            t += n
        else:
            t += 1
    out[lost] = np.nan
    out[~in_image(out, width, height)] = np.nan
    return out.astype(np.float32)
