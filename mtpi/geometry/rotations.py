"""Rotations: the one place mtpi converts between matrices, rotation vectors and quaternions.

Two quaternion conventions meet here, and every function names the one it takes or returns:

* ``wxyz`` (scalar first): MuJoCo's (``body_quat``, ``mocap_quat``, ``cam_quat``, ``xquat``).
* ``xyzw`` (scalar last): robosuite's and scipy's default, the store's ``robot/eef_quat``.

Rotation matrices (..., 3, 3) act on column vectors (``p' = R p``); rotation vectors are
axis * angle [rad]. numpy float64 throughout. The axis-angle <-> matrix closed forms skip
scipy's ``Rotation`` in the control loop, which pays them every step (docs/architecture.md).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "axis_angle_to_matrix",
    "euler_to_quat_wxyz",
    "matrix_to_axis_angle",
    "matrix_to_quat_wxyz",
    "matrix_to_quat_xyzw",
    "quat_wxyz_about_y",
    "quat_wxyz_to_matrix",
    "quat_xyzw_to_matrix",
    "rotate_wxyz",
    "rotation_angle",
    "slerp_wxyz",
]


# ----------------------------------------------------------------------------- rotation vectors


def axis_angle_to_matrix(rotvec) -> np.ndarray:
    """Rotation vectors (..., 3) (axis * angle [rad]) -> rotation matrices (..., 3, 3).

    Rodrigues' formula; below 0.1 rad, Taylor series for sin(th)/th and (1 - cos(th))/th^2.
    """
    r = np.asarray(rotvec, dtype=np.float64)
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


def matrix_to_axis_angle(R) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> rotation vectors (..., 3), angle in [0, pi].

    Closed form from the trace and the skew part; within 1e-3 rad of pi, where the skew part
    vanishes, scipy's robust path. At exactly pi the sign of the axis is arbitrary.
    """
    m = np.asarray(R, dtype=np.float64)
    cos = np.clip((m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2] - 1) / 2, -1.0, 1.0)
    th = np.arccos(cos)
    v = np.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1
    )
    small = th < 1e-4
    factor = np.where(small, 0.5 + th * th / 12, th / (2 * np.sin(np.where(small, 1.0, th))))
    out = v * factor[..., None]  # v = 2 sin(th) * axis
    near_pi = th > np.pi - 1e-3
    if np.any(near_pi):
        out[near_pi] = Rotation.from_matrix(m[near_pi].reshape(-1, 3, 3)).as_rotvec()
    return out


def rotation_angle(R) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> their angles (...) [rad] in [0, pi] (scipy's)."""
    return Rotation.from_matrix(R).magnitude()


# ----------------------------------------------------------------------------- quaternions


def matrix_to_quat_wxyz(R) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> MuJoCo quaternions (..., 4) wxyz, sign as scipy gives it."""
    return Rotation.from_matrix(R).as_quat(scalar_first=True)


def matrix_to_quat_xyzw(R) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> quaternions (..., 4) xyzw (the store's ``eef_quat``)."""
    return Rotation.from_matrix(R).as_quat()


def quat_wxyz_to_matrix(q) -> np.ndarray:
    """MuJoCo quaternions (..., 4) wxyz -> rotation matrices (..., 3, 3)."""
    return Rotation.from_quat(q, scalar_first=True).as_matrix()


def quat_xyzw_to_matrix(q) -> np.ndarray:
    """Quaternions (..., 4) xyzw (the store's ``eef_quat``) -> rotation matrices (..., 3, 3)."""
    return Rotation.from_quat(q).as_matrix()


def rotate_wxyz(q, v) -> np.ndarray:
    """Vectors v (..., 3) turned by the MuJoCo quaternion q (4,) wxyz -> (..., 3)."""
    return Rotation.from_quat(q, scalar_first=True).apply(v)


def euler_to_quat_wxyz(seq: str, angles, degrees: bool = False) -> np.ndarray:
    """Euler angles (scipy's ``seq``: lowercase extrinsic, uppercase intrinsic) -> wxyz (..., 4)."""
    return Rotation.from_euler(seq, angles, degrees=degrees).as_quat(scalar_first=True)


def quat_wxyz_about_y(a: float) -> np.ndarray:
    """The rotation by ``a`` [rad] about the y axis as a wxyz quaternion (4,)."""
    return np.array([np.cos(a / 2), 0.0, np.sin(a / 2), 0.0])


def slerp_wxyz(q0: np.ndarray, q1: np.ndarray, a: float) -> np.ndarray:
    """Unit quaternions q0, q1 (4,) wxyz and a fraction ``a`` in [0, 1] -> (4,) wxyz on the
    shorter arc from q0 (a = 0) to q1 (a = 1); normalised linear interpolation where
    q0 . q1 > 0.9995 (sin(th) would be tiny)."""
    d = float(np.dot(q0, q1))
    if d < 0:
        q1, d = -q1, -d
    if d > 0.9995:
        q = q0 + a * (q1 - q0)
        return q / np.linalg.norm(q)
    th = np.arccos(d)
    return (np.sin((1 - a) * th) * q0 + np.sin(a * th) * q1) / np.sin(th)
