"""Pinhole camera model: intrinsics, extrinsics, projection (numpy float64).

Conventions
-----------
* Pixels (u, v) are floats with the origin at the top-left corner of the image as stored
  (row 0 at the top), u to the right, v down. Pixel (i, j) covers [i, i+1) x [j, j+1), so its
  centre is at (i + 0.5, j + 0.5) and the image centre is (W/2, H/2) (MuJoCo's convention;
  OpenCV's integer-centred convention would put it at ((W-1)/2, (H-1)/2)).
* ``K`` is the 3x3 intrinsic matrix; ``cam_to_world`` is a rigid 4x4 transform whose camera
  axes follow OpenCV: x right, y down (in the image), z forward (viewing direction).
  MuJoCo cameras use OpenGL axes (x right, y up, z backward): convert with
  ``cam_to_world_cv = cam_to_world_gl @ diag(1, -1, -1, 1)``.
* World coordinates are in metres.
"""

from __future__ import annotations

import math

import numpy as np

from mtpi.geometry.se3 import invert_transform

__all__ = ["intrinsics_from_fovy", "look_at", "project", "projection_matrix"]


def intrinsics_from_fovy(fovy_deg: float, width: int, height: int) -> np.ndarray:
    """Intrinsics K (3, 3) of a camera with vertical field of view ``fovy_deg`` [degrees].

    Square pixels: fx = fy = 0.5 * height / tan(fovy / 2); principal point (width/2, height/2)
    (pixel centres at +0.5, as in MuJoCo).
    """
    if not 0.0 < fovy_deg < 180.0:
        raise ValueError(f"fovy_deg must be in (0, 180) degrees, got {fovy_deg}")
    f = 0.5 * height / math.tan(math.radians(fovy_deg) / 2.0)
    return np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]])


def projection_matrix(K, cam_to_world):
    """P = K @ inv(cam_to_world)[:3] -> (..., 3, 4), mapping homogeneous world points to pixels.

    K (..., 3, 3), cam_to_world (..., 4, 4) rigid (leading dimensions broadcast).
    """
    K = np.asarray(K, dtype=np.float64)
    world_to_cam = invert_transform(cam_to_world)
    return K @ world_to_cam[..., :3, :]


def project(points, K, cam_to_world):
    """Project world points (..., 3) [m] -> (uv (..., 2) [px], depth (...) [m]).

    ``depth`` is the camera-frame z coordinate; points with depth <= 0 are behind the camera
    and their uv is meaningless (inf/NaN at depth 0). K (3, 3) and cam_to_world (4, 4) are
    usually a single camera; batched cameras (..., 3, 3) / (..., 4, 4) broadcast against the
    leading dimensions of ``points`` (e.g. points (V, N, 3) with cameras (V, 1, 4, 4)).
    """
    points = np.asarray(points, dtype=np.float64)
    K = np.asarray(K, dtype=np.float64)
    T = np.asarray(cam_to_world, dtype=np.float64)
    R, t = T[..., :3, :3], T[..., :3, 3]
    # camera frame: p_cam = R^T (p - t)
    p_cam = np.einsum("...i,...ij->...j", points - t, R)
    q = np.einsum("...ij,...j->...i", K, p_cam)
    return q[..., :2] / q[..., 2:3], p_cam[..., 2]


def in_image(uv, width: int, height: int):
    """(..., 2) pixels -> (...,) bool: finite and inside a ``width`` x ``height`` image."""
    u, v = uv[..., 0], uv[..., 1]
    return (u >= 0) & (u < width) & (v >= 0) & (v < height)


def look_at(eye, target, up=(0.0, 0.0, 1.0)):
    """cam_to_world (4, 4) of a camera at ``eye`` (3,) looking at ``target`` (3,), OpenCV axes.

    z points from eye to target, x = z cross up (image right), y = z cross x (image down), so
    ``up`` appears towards the top of the image. Raises ValueError if eye == target or the
    viewing direction is parallel to ``up``.
    """
    eye = np.asarray(eye, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    up = np.asarray(up, dtype=np.float64)

    def unit(v, what):
        n = float(np.linalg.norm(v))
        if n < 1e-12:
            raise ValueError(f"look_at: {what}; choose a different eye/target/up")
        return v / n

    z = unit(target - eye, "eye and target coincide")
    x = unit(np.cross(z, up), "viewing direction is parallel to `up`")
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T
