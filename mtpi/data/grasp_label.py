"""Grasp labels for human video from images, as in the paper (not from simulator contacts).

A frame counts as "touching" when the thumb tip and at least one other fingertip are both within
``radius_px`` of the object's instance mask. The grasp is registered after ``consecutive`` such
frames in a row, and then those frames are marked closed too; it lasts while the frames keep
touching. Frames without a tracked hand never touch.
"""

from __future__ import annotations

import cv2
import numpy as np

from mtpi.data.config import GraspLabelConfig
from mtpi.sim.tasks import task_spec

THUMB_TIP = 4


def mask_distance(mask: np.ndarray) -> np.ndarray:
    """(H, W) bool object mask -> (H, W) float32 distance in pixels to the nearest mask pixel."""
    if not mask.any():
        return np.full(mask.shape, np.inf, dtype=np.float32)
    return cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, 5)


def touching(joints: np.ndarray, dist: np.ndarray, cfg: GraspLabelConfig) -> np.ndarray:
    """``joints`` (T, 21, 2) pixels (NaN = lost), ``dist`` (T, H, W) -> (T,) bool."""
    T, H, W = dist.shape

    def near(j: int) -> np.ndarray:
        uv = joints[:, j]
        ok = np.isfinite(uv).all(-1)
        u = np.clip(np.nan_to_num(uv[:, 0]), 0, W - 1).astype(int)
        v = np.clip(np.nan_to_num(uv[:, 1]), 0, H - 1).astype(int)
        return ok & (dist[np.arange(T), v, u] <= cfg.radius_px)

    others = np.any([near(j) for j in cfg.other_tips], axis=0)
    return near(THUMB_TIP) & others


def labels_grasps(task: str, cfg: GraspLabelConfig) -> bool:
    """Whether human video of ``task`` gets grasp labels: in the tasks that grasp their object
    (``TaskSpec.grasps``, as the paper), or everywhere with ``prehensile_only=false``."""
    return task_spec(task).prehensile or not cfg.prehensile_only


def grasp_labels(joints: np.ndarray, dist: np.ndarray, cfg: GraspLabelConfig) -> np.ndarray:
    """(T,) uint8 grasp labels from touching frames with the consecutive-frame rule."""
    touch = touching(joints, dist, cfg)
    labels = np.zeros(len(touch), dtype=np.uint8)
    run = 0
    for t, hit in enumerate(touch):
        run = run + 1 if hit else 0
        if run >= cfg.consecutive:
            labels[t - run + 1 : t + 1] = 1
    return labels
