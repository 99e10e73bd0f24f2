"""Multi-view linear (DLT) triangulation of many points at once (numpy float64).

Pixel and camera conventions are those of :mod:`mtpi.geometry.camera`; ``P`` (V, 3, 4) are the
projection matrices ``K @ inv(cam_to_world)[:3]`` of the V views.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["DegenerateViewsError", "camera_center", "reprojection_errors", "triangulate"]

# Largest pairwise distance between camera centres, relative to max(1 m, largest |centre|),
# below which the whole camera set is treated as having no baseline.
_MIN_RELATIVE_BASELINE = 1e-6


class DegenerateViewsError(ValueError):
    """The set of views cannot triangulate anything (too few views, no baseline, bad P)."""


def camera_center(P):
    """World position [m] of the camera centres of P (..., 3, 4) -> (..., 3).

    The centre C is the null vector of P: P @ [C, 1] = 0, i.e. C = -inv(P[:, :3]) @ P[:, 3].
    Requires finite perspective cameras (invertible left 3x3 block).
    """
    P = np.asarray(P, dtype=np.float64)
    return -np.linalg.solve(P[..., :3], P[..., 3:])[..., 0]


def _check_views(P: np.ndarray) -> None:
    """Raise DegenerateViewsError if the views (V, 3, 4) cannot triangulate any point."""
    if P.ndim != 3 or P.shape[1:] != (3, 4):
        raise ValueError(f"P must have shape (V, 3, 4), got {P.shape}")
    V = P.shape[0]
    if V < 2:
        raise DegenerateViewsError(
            f"triangulation needs at least 2 views, got {V}; pass the projection matrices of "
            "two or more cameras at different positions"
        )
    bad = np.flatnonzero(~np.isfinite(P).all(axis=(1, 2)))
    if bad.size:
        raise DegenerateViewsError(
            f"projection matrices of views {bad.tolist()} contain NaN/inf; fix those cameras' "
            "intrinsics/extrinsics"
        )
    cond = np.linalg.cond(P[:, :, :3])
    bad = np.flatnonzero(~(cond < 1e12))
    if bad.size:
        raise DegenerateViewsError(
            f"views {bad.tolist()} are not finite perspective cameras (singular P[:, :3]); "
            "build P with projection_matrix(K, cam_to_world) from a valid K and rigid pose"
        )
    C = camera_center(P)
    baseline = np.linalg.norm(C[:, None] - C[None], axis=-1).max()
    scale = max(1.0, float(np.linalg.norm(C, axis=-1).max()))
    if baseline <= _MIN_RELATIVE_BASELINE * scale:
        raise DegenerateViewsError(
            f"all {V} camera centres coincide (largest baseline {baseline:.2e} m), so depth is "
            "unobservable; use views from cameras at different positions (duplicated camera?)"
        )


@functools.lru_cache(maxsize=64)
def _check_views_once(P_bytes: bytes, shape: tuple) -> None:
    """``_check_views`` memoised on the matrices: a control loop triangulates with the same
    cameras every cycle (failures raise every time; only passes are cached)."""
    _check_views(np.frombuffer(P_bytes, dtype=np.float64).reshape(shape))


def reprojection_errors(X, uv, P):
    """Pixel distance between the projection of X (..., 3) and uv (V, ..., 2) in each view.

    P (V, 3, 4). Returns (V, ...) [px]; NaN where X or uv is NaN.
    """
    X = np.asarray(X, dtype=np.float64)
    uv = np.asarray(uv, dtype=np.float64)
    P = np.asarray(P, dtype=np.float64)
    Xh = np.concatenate([X, np.ones_like(X[..., :1])], axis=-1)
    V = P.shape[0]
    proj = (P.reshape(V, 1, 3, 4) @ Xh.reshape(1, -1, 4, 1))[..., 0]  # (V, N, 3)
    uv_hat = proj[..., :2] / proj[..., 2:]
    err = np.linalg.norm(uv_hat - uv.reshape(V, -1, 2), axis=-1)
    return err.reshape((V,) + tuple(X.shape[:-1]))


def triangulate(uv, P, valid=None):
    """Linear n-view triangulation (DLT) of many points.

    Args:
        uv: (V, ..., 2) pixel observations of the same points in V views.
        P: (V, 3, 4) projection matrices (see ``camera.projection_matrix``).
        valid: optional (V, ...) bool mask of usable observations; NaN in uv is also invalid.

    Returns:
        X (..., 3) world points [m] and reproj_err (...) mean pixel reprojection error over
        the views used. Points seen in fewer than 2 valid views, or whose linear system is
        rank-deficient (e.g. parallel rays), are NaN in both.

    Each point solves the homogeneous system of rows u P3 - P1, v P3 - P2 (one pair per valid
    view, each row normalised to unit length; world coordinates are centred/scaled by the
    camera centres for conditioning) with one batched SVD over (N, 2V, 4). Points are solved
    independently, so results do not depend on point order or batching.

    Raises:
        DegenerateViewsError: fewer than 2 views, non-finite or singular P, or all camera
            centres (near-)identical (no baseline).
    """
    uv = np.asarray(uv, dtype=np.float64)
    P = np.asarray(P, dtype=np.float64)
    _check_views_once(np.ascontiguousarray(P, dtype=np.float64).tobytes(), P.shape)
    V = P.shape[0]
    if uv.shape[0] != V or uv.shape[-1] != 2:
        raise ValueError(f"uv must have shape (V={V}, ..., 2), got {tuple(uv.shape)}")
    batch = tuple(uv.shape[1:-1])
    uvf = uv.reshape(V, -1, 2)
    N = uvf.shape[1]

    ok = np.isfinite(uvf).all(axis=-1)  # (V, N)
    if valid is not None:
        valid = np.broadcast_to(np.asarray(valid, dtype=bool), (V,) + batch)
        ok = ok & valid.reshape(V, N)
    uv0 = np.where(ok[..., None], uvf, np.zeros_like(uvf))

    # Condition the world frame: X = c + s * X', so P X = (P @ N) X' with N = [[s I, c], [0, 1]].
    C = camera_center(P)
    c = C.mean(axis=0)
    s = max(float(np.linalg.norm(C - c, axis=-1).mean()), 1e-12)
    Nrm = np.eye(4)
    Nrm[:3, :3] *= s
    Nrm[:3, 3] = c
    Pn = P @ Nrm  # (V, 3, 4)

    # Rows u P3 - P1 and v P3 - P2: (V, N, 2, 4)
    A = uv0[..., :, None] * Pn[:, None, 2:3, :] - Pn[:, None, :2, :]
    norm = np.linalg.norm(A, axis=-1, keepdims=True)
    A = A / np.where(norm > 0, norm, np.ones_like(norm))
    A = A * ok[..., None, None]
    A = A.transpose(1, 0, 2, 3)
    A = A.reshape(N, 2 * V, 4)

    _, sv, Vh = np.linalg.svd(A, full_matrices=False)
    h = Vh[:, -1, :]  # (N, 4), unit norm
    eps = float(np.finfo(np.float64).eps)
    tol = 1e3 * eps
    n_ok = ok.sum(axis=0)
    bad = (n_ok < 2) | (sv[:, -2] <= tol * sv[:, 0]) | (np.abs(h[:, 3]) <= tol)
    h3 = np.where(bad, np.ones_like(h[:, 3]), h[:, 3])
    Xn = h[:, :3] / h3[:, None]
    X = Xn * Nrm[0, 0] + Nrm[:3, 3]
    X = np.where(bad[:, None], np.full_like(X, float("nan")), X)

    err = reprojection_errors(X, uvf, P)  # (V, N)
    err = np.where(ok, err, np.zeros_like(err)).sum(axis=0)
    n_used = np.where(n_ok > 0, n_ok, np.ones_like(n_ok))
    mean_err = err / n_used
    mean_err = np.where(bad, np.full_like(mean_err, float("nan")), mean_err)
    return X.reshape(batch + (3,)), mean_err.reshape(batch)
