"""The one image resize of mtpi: camera frames -> the policy's S x S input, keypoints with them.

Used by the training windows (``data/windows.py``) and by a policy's ``predict`` in closed loop,
so the same frame gives the same uint8 tensor on both paths (OpenCV ``INTER_AREA``).
"""

from __future__ import annotations

import cv2
import numpy as np


def resize_frames(rgb: np.ndarray, size: int) -> np.ndarray:
    """(N, H, W, 3) uint8 -> (N, size, size, 3) uint8 (the input itself when already that size)."""
    if rgb.dtype != np.uint8:
        raise TypeError(f"camera frames must be uint8, got {rgb.dtype}")
    if rgb.shape[1:3] == (size, size):
        return rgb
    dsize = (size, size)
    return np.stack([cv2.resize(f, dsize, interpolation=cv2.INTER_AREA) for f in rgb])


def keypoint_scale(height: int, width: int, size: int) -> np.ndarray:
    """(2,) factors (u, v) taking pixel coordinates of an H x W frame to the resized frame."""
    return np.array([size / width, size / height], dtype=np.float32)
