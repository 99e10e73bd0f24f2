"""Rigid transforms (SE(3)) for numpy and torch, batched over leading dimensions.

Every function dispatches on the type of its first array argument: torch tensors in ->
torch tensors out (same dtype/device; other array arguments are converted to match),
anything else -> numpy float64. Transforms are 4x4 homogeneous matrices ``T = [[R, t], [0, 1]]``
that map points as ``p' = R p + t``; translations are in metres, angles in radians.
"""

from __future__ import annotations

import functools

import numpy as np
import torch
from scipy.spatial.transform import Rotation

__all__ = [
    "axis_angle_to_matrix",
    "compose",
    "invert_transform",
    "make_transform",
    "matrix_to_axis_angle",
    "transform_points",
]


# ----------------------------------------------------------------------------- backend helpers
# (shared by the other mtpi.geometry modules)


def _is_torch(x) -> bool:
    return isinstance(x, torch.Tensor)


def _to_backend(x, like):
    """Convert ``x`` to the backend of ``like``: a float tensor on like's device, or float64 numpy."""
    if _is_torch(like):
        dtype = like.dtype if like.is_floating_point() else torch.get_default_dtype()
        return torch.as_tensor(x, dtype=dtype, device=like.device)
    if _is_torch(x):
        x = x.detach().cpu().numpy()
    return np.asarray(x, dtype=np.float64)


def _to_numpy(x) -> np.ndarray:
    """Any array -> float64 numpy (detaching / copying torch tensors to host)."""
    if _is_torch(x):
        x = x.detach().cpu().numpy()
    return np.asarray(x, dtype=np.float64)


def _mT(x):
    """Swap the last two axes (batched matrix transpose)."""
    return x.mT if _is_torch(x) else np.swapaxes(x, -1, -2)


def _eye_like(x, n: int):
    if _is_torch(x):
        return torch.eye(n, dtype=x.dtype, device=x.device)
    return np.eye(n)


# ----------------------------------------------------------------------------- transforms


def make_transform(R, t):
    """Rotation R (..., 3, 3) and translation t (..., 3) [m] -> T (..., 4, 4).

    Leading dimensions of R and t broadcast.
    """
    R = _to_backend(R, R)
    t = _to_backend(t, R)
    batch = tuple(np.broadcast_shapes(tuple(R.shape[:-2]), tuple(t.shape[:-1])))
    if _is_torch(R):
        T = torch.zeros(batch + (4, 4), dtype=R.dtype, device=R.device)
    else:
        T = np.zeros(batch + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def invert_transform(T):
    """Inverse of rigid transforms T (..., 4, 4): [[R^T, -R^T t], [0, 1]]."""
    T = _to_backend(T, T)
    Rt = _mT(T[..., :3, :3])
    t = T[..., :3, 3]
    return make_transform(Rt, -(Rt @ t[..., None])[..., 0])


def compose(*Ts):
    """Matrix product T1 @ T2 @ ... @ Tk of (..., 4, 4) transforms (Tk is applied first)."""
    if not Ts:
        raise ValueError("compose() needs at least one transform")
    first = _to_backend(Ts[0], Ts[0])
    return functools.reduce(lambda a, b: a @ _to_backend(b, first), Ts[1:], first)


def transform_points(T, points):
    """Apply T (..., 4, 4) to points (..., N, 3) [m] -> (..., N, 3).

    All N points of a batch element share one transform; leading dimensions broadcast
    (a single T (4, 4) applies to any points (..., 3)).
    """
    T = _to_backend(T, T)
    points = _to_backend(points, T)
    R = T[..., :3, :3]
    t = T[..., :3, 3]
    return points @ _mT(R) + t[..., None, :]


# ----------------------------------------------------------------------------- rotations


def _skew(r):
    """(..., 3) -> (..., 3, 3) cross-product matrices [r]_x (torch)."""
    x, y, z = r.unbind(-1)
    o = torch.zeros_like(x)
    return torch.stack([o, -z, y, z, o, -x, -y, x, o], dim=-1).reshape(r.shape[:-1] + (3, 3))


# numpy closed forms: scipy's Rotation costs ~20-40 us per call of object set-up, which the
# control loop pays every step; these are a few us and fall back to scipy only near pi.
def _np_axis_angle_to_matrix(r: np.ndarray) -> np.ndarray:
    th2 = (r * r).sum(-1)[..., None, None]
    small = th2 < 1e-2
    th = np.sqrt(np.where(small, 1.0, th2))
    A = np.where(small, 1 - th2 / 6 * (1 - th2 / 20 * (1 - th2 / 42)), np.sin(th) / th)
    B = np.where(
        small, 0.5 * (1 - th2 / 12 * (1 - th2 / 30 * (1 - th2 / 56))), (1 - np.cos(th)) / (th * th)
    )
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    o = np.zeros_like(x)
    K = np.stack([o, -z, y, z, o, -x, -y, x, o], axis=-1).reshape(r.shape[:-1] + (3, 3))
    return np.eye(3) + A * K + B * (K @ K)


def _np_matrix_to_axis_angle(m: np.ndarray) -> np.ndarray:
    cos = np.clip((m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2] - 1) / 2, -1.0, 1.0)
    th = np.arccos(cos)
    v = np.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1
    )
    small = th < 1e-4
    factor = np.where(small, 0.5 + th * th / 12, th / (2 * np.sin(np.where(small, 1.0, th))))
    out = v * factor[..., None]  # v = 2 sin(th) * axis
    near_pi = th > np.pi - 1e-3  # the skew part vanishes: take scipy's robust path
    if np.any(near_pi):
        out[near_pi] = Rotation.from_matrix(m[near_pi].reshape(-1, 3, 3)).as_rotvec()
    return out


def axis_angle_to_matrix(rotvec):
    """Rotation vectors (..., 3) (axis * angle [rad]) -> rotation matrices (..., 3, 3)."""
    if not _is_torch(rotvec):
        return _np_axis_angle_to_matrix(np.asarray(rotvec, dtype=np.float64))
    r = _to_backend(rotvec, rotvec)
    th2 = (r * r).sum(-1)[..., None, None]
    small = th2 < 1e-2  # theta < 0.1 rad: Taylor series (exact to ~1e-18 there)
    th = torch.sqrt(torch.where(small, torch.ones_like(th2), th2))
    # A = sin(th)/th, B = (1 - cos(th))/th^2
    A_series = 1 - th2 / 6 * (1 - th2 / 20 * (1 - th2 / 42 * (1 - th2 / 72)))
    B_series = 0.5 * (1 - th2 / 12 * (1 - th2 / 30 * (1 - th2 / 56 * (1 - th2 / 90))))
    A = torch.where(small, A_series, torch.sin(th) / th)
    B = torch.where(small, B_series, (1 - torch.cos(th)) / (th * th))
    K = _skew(r)
    return _eye_like(r, 3) + A * K + B * (K @ K)


def _matrix_to_quaternion(R):
    """(..., 3, 3) -> unit quaternions (..., 4) as (w, x, y, z) with w >= 0 (torch)."""
    m = R
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    # 2|w|, 2|x|, 2|y|, 2|z|; the largest is >= 1, so dividing by it is well conditioned.
    q_abs = torch.sqrt(
        torch.clamp(
            torch.stack(
                [
                    1 + m00 + m11 + m22,
                    1 + m00 - m11 - m22,
                    1 - m00 + m11 - m22,
                    1 - m00 - m11 + m22,
                ],
                dim=-1,
            ),
            min=0.0,
        )
    )
    d21, d02, d10 = (
        m[..., 2, 1] - m[..., 1, 2],
        m[..., 0, 2] - m[..., 2, 0],
        m[..., 1, 0] - m[..., 0, 1],
    )
    s10, s02, s21 = (
        m[..., 1, 0] + m[..., 0, 1],
        m[..., 0, 2] + m[..., 2, 0],
        m[..., 2, 1] + m[..., 1, 2],
    )
    # row i = 4 * q_i * (w, x, y, z)
    rows = torch.stack(
        [
            torch.stack([q_abs[..., 0] ** 2, d21, d02, d10], dim=-1),
            torch.stack([d21, q_abs[..., 1] ** 2, s10, s02], dim=-1),
            torch.stack([d02, s10, q_abs[..., 2] ** 2, s21], dim=-1),
            torch.stack([d10, s02, s21, q_abs[..., 3] ** 2], dim=-1),
        ],
        dim=-2,
    )
    cand = rows / (2 * q_abs.clamp(min=0.1))[..., None]
    best = q_abs.argmax(dim=-1)[..., None, None].expand(q_abs.shape[:-1] + (1, 4))
    q = torch.take_along_dim(cand, best, dim=-2)[..., 0, :]
    q = q / torch.linalg.vector_norm(q, dim=-1, keepdim=True)
    return torch.where(q[..., :1] < 0, -q, q)


def matrix_to_axis_angle(R):
    """Rotation matrices (..., 3, 3) -> rotation vectors (..., 3), angle in [0, pi].

    At exactly pi the sign of the axis is arbitrary (r and -r are the same rotation).
    """
    if not _is_torch(R):
        return _np_matrix_to_axis_angle(np.asarray(R, dtype=np.float64))
    q = _matrix_to_quaternion(_to_backend(R, R))
    w, v = q[..., :1], q[..., 1:]
    n = torch.linalg.vector_norm(v, dim=-1, keepdim=True)
    small = n < 1e-6
    n_safe = torch.where(small, torch.ones_like(n), n)
    w_safe = torch.where(small, w, torch.ones_like(w))  # w ~ 1 where n is small
    # angle / n = 2 atan2(n, w) / n; for small n: 2/w * (1 - n^2 / (3 w^2))
    factor = torch.where(
        small,
        2 / w_safe * (1 - n * n / (3 * w_safe * w_safe)),
        2 * torch.atan2(n_safe, w) / n_safe,
    )
    return v * factor
