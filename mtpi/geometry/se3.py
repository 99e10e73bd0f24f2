"""Rigid transforms (SE(3)), numpy float64, batched over leading dimensions.

Transforms are 4x4 homogeneous matrices ``T = [[R, t], [0, 1]]`` that map points as
``p' = R p + t``; translations are in metres. Rotations: ``mtpi.geometry.rotations``.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["compose", "invert_transform", "make_transform", "transform_points"]


def make_transform(R, t) -> np.ndarray:
    """Rotation R (..., 3, 3) and translation t (..., 3) [m] -> T (..., 4, 4).

    Leading dimensions of R and t broadcast.
    """
    R = np.asarray(R, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    batch = tuple(np.broadcast_shapes(tuple(R.shape[:-2]), tuple(t.shape[:-1])))
    T = np.zeros(batch + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def invert_transform(T) -> np.ndarray:
    """Inverse of rigid transforms T (..., 4, 4): [[R^T, -R^T t], [0, 1]]."""
    T = np.asarray(T, dtype=np.float64)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    t = T[..., :3, 3]
    return make_transform(Rt, -(Rt @ t[..., None])[..., 0])


def compose(*Ts) -> np.ndarray:
    """Matrix product T1 @ T2 @ ... @ Tk of (..., 4, 4) transforms (Tk is applied first)."""
    if not Ts:
        raise ValueError("compose() needs at least one transform")
    first = np.asarray(Ts[0], dtype=np.float64)
    return functools.reduce(lambda a, b: a @ np.asarray(b, dtype=np.float64), Ts[1:], first)


def transform_points(T, points) -> np.ndarray:
    """Apply T (..., 4, 4) to points (..., N, 3) [m] -> (..., N, 3).

    All N points of a batch element share one transform; leading dimensions broadcast
    (a single T (4, 4) applies to any points (..., 3)).
    """
    T = np.asarray(T, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    R = T[..., :3, :3]
    t = T[..., :3, 3]
    return points @ np.swapaxes(R, -1, -2) + t[..., None, :]
