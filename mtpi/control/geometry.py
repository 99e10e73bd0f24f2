"""The geometry of the paper's "Action Inference" (numpy, batched; no loop over points or
steps): tracks of two calibrated views -> 3D points -> one rigid motion per future step ->
end-effector targets -> per-control-step targets and the OSC_POSE command toward them. The
steps, the outlier gates and the shapes: ``mtpi.control.tracks_to_actions``."""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from mtpi.control.config import ControlConfig
from mtpi.core.schema import CameraParams
from mtpi.geometry import (
    apply_rigid,
    axis_angle_to_matrix,
    fit_rigid,
    matrix_to_axis_angle,
    projection_matrix,
    triangulate,
)


def projection_matrices(cameras) -> np.ndarray:
    """(V, 3, 4) projection matrices of V cameras.

    ``cameras``: an array (V, 3, 4) of projection matrices, or a sequence whose items are
    ``(K, cam_to_world)`` pairs, ``CameraParams`` (``mtpi.core.schema``) or dicts with keys
    ``K`` and ``cam_to_world`` (OpenCV axes, see ``mtpi.geometry.camera``).
    """
    if isinstance(cameras, np.ndarray):
        P = np.asarray(cameras, dtype=np.float64)
        if P.ndim == 3 and P.shape[1:] == (3, 4):
            return P
        raise ValueError(f"a camera array must be (V, 3, 4) projection matrices, got {P.shape}")
    Ks, Ts = [], []
    for cam in cameras:
        if isinstance(cam, CameraParams):
            K, T = cam.K_array(), cam.cam_to_world_array()
        elif isinstance(cam, dict):
            K, T = cam["K"], cam["cam_to_world"]
        else:
            K, T = cam
        Ks.append(np.asarray(K, dtype=np.float64))
        Ts.append(np.asarray(T, dtype=np.float64))
    return projection_matrix(np.stack(Ks), np.stack(Ts))


def _project_P(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Pixels (V, K, 2) of world points X (K, 3) in the views of P (V, 3, 4)."""
    q = np.einsum("vij,kj->vki", P[:, :, :3], X) + P[:, None, :, 3]
    return q[..., :2] / q[..., 2:]


def triangulate_tracks(tracks, cameras, valid=None):
    """Triangulate the tracks of V views.

    Args:
        tracks: (V, H, K, 2) pixels (any leading shape after V works); NaN = missing.
        cameras: V cameras (see ``projection_matrices``).
        valid: optional (V, H, K) bool mask of usable observations.

    Returns:
        X (H, K, 3) world points [m] and err (H, K) mean reprojection error [px] over the views
        used; both NaN where fewer than 2 views observe a point.
    """
    uv = np.asarray(tracks, dtype=np.float64)
    return triangulate(uv, projection_matrices(cameras), valid)


@functools.lru_cache(maxsize=256)
def _smoother(weights: tuple[float, ...], degree: int) -> np.ndarray:
    """(H, H+1) matrix taking samples at t=0..H (with these weights) to the weighted
    least-squares polynomial of ``degree`` evaluated at t=1..H. Cached: masks repeat from one
    plan to the next, and the small solves are slow (docs/architecture.md)."""
    w = np.asarray(weights)
    V = np.polynomial.legendre.legvander(np.linspace(-1.0, 1.0, len(w)), degree)  # (H+1, D)
    VtW = V.T * w
    return V[1:] @ np.linalg.pinv(VtW @ V) @ VtW


def smooth_tracks_3d(current_3d, future_3d, ok, degree: int):
    """Least-squares polynomial in time through each keypoint's 3D track (noise is per step,
    motion is smooth). ``current_3d`` (K, 3) at t=0, ``future_3d`` (H, K, 3) at t=1..H, ``ok``
    (H, K) usable points; returns the smoothed (H, K, 3): NaN where a keypoint has fewer than
    ``degree + 1`` usable samples, and after a keypoint's last usable step (a polynomial runs
    off past its data, docs/architecture.md), so the fit holds those steps instead. The current
    point anchors the fit with a large weight."""
    H, K = future_3d.shape[:2]
    X = np.concatenate([current_3d[None], future_3d])  # (H+1, K, 3)
    w = np.concatenate([np.isfinite(current_3d).all(-1)[None] * 100.0, ok.astype(float)])
    X = np.where(w[..., None] > 0, X, 0.0)
    enough = (w[1:] > 0).sum(0) >= degree + 1
    S = np.stack([_smoother(tuple(w[:, k]), degree) for k in range(K)])  # (K, H, H+1), cached
    out = np.einsum("kts,skc->tkc", S, X)
    out[:, ~enough] = np.nan
    last = np.where(ok.any(0), H - 1 - np.argmax(ok[::-1], axis=0), -1)  # (K,) last usable step
    out[np.arange(H)[:, None] > last[None]] = np.nan
    return out


def _spans_plane(points: np.ndarray, ok: np.ndarray, rel_tol: float = 1e-6) -> np.ndarray:
    """(G, K, 3), (G, K) -> (G,) True where the ok points are not collinear/coincident."""
    w = ok.astype(np.float64)
    n = np.maximum(w.sum(-1, keepdims=True), 1.0)
    p = np.where(ok[..., None], points, 0.0)
    c = (p * w[..., None]).sum(-2) / n
    d = (p - c[..., None, :]) * w[..., None]
    # eigenvalues of the 3x3 scatter = squared singular values of d; cheaper than svd(d)
    ev = np.sqrt(np.maximum(np.linalg.eigvalsh(np.swapaxes(d, -1, -2) @ d), 0.0))  # ascending
    return ev[..., 1] > rel_tol * np.maximum(ev[..., 2], 1e-12)


def _fit_batch(src, dst, ok):
    """fit_rigid for each step g of (G, K, 3) with masks ok (G, K); NaN where it cannot fit."""
    try:
        return fit_rigid(src, dst, weights=ok.astype(np.float64))
    except ValueError:  # a near-degenerate step: fit one by one, mark failures
        R = np.full(src.shape[:-2] + (3, 3), np.nan)
        t = np.full(src.shape[:-2] + (3,), np.nan)
        for g in range(src.shape[0]):
            try:
                R[g], t[g] = fit_rigid(src[g], dst[g], weights=ok[g].astype(np.float64))
            except ValueError:
                pass
        return R, t


def _hold_last(x: np.ndarray, valid: np.ndarray, before) -> np.ndarray:
    """(H, ...) values where each invalid step holds the last valid one (``before`` it, the
    value of ``before``, broadcast against a step)."""
    last = np.maximum.accumulate(np.where(valid, np.arange(len(x)), -1))
    held = x[np.maximum(last, 0)]
    return np.where((last >= 0).reshape(-1, *[1] * (x.ndim - 1)), held, before)


class StepFit(NamedTuple):
    """``fit_step_transforms``: future ~ R @ current + t for each of H steps of K keypoints."""

    R: np.ndarray  # (H, 3, 3)
    t: np.ndarray  # (H, 3) [m]
    used: np.ndarray  # (H, K) bool: the points each step's fit used
    held: np.ndarray  # (H,) bool: steps that hold the previous step's transform


def _usable_points(cur: np.ndarray, fut: np.ndarray, valid) -> np.ndarray:
    """(H, K) points finite now and in the step, and ``valid`` (H, K) where given."""
    H, K = fut.shape[:2]
    ok = np.isfinite(fut).all(-1) & np.isfinite(cur).all(-1)[None]
    if valid is not None:
        ok &= np.broadcast_to(np.asarray(valid, dtype=bool), (H, K))
    return ok


def _drop_worst_points(s, d, m, R, t, max_residual_m: float, n_min: int) -> None:
    """Refit steps (G, K, 3) without their worst point while its residual exceeds
    ``max_residual_m`` [m] and more than ``n_min`` points remain; updates R (G, 3, 3),
    t (G, 3) and the masks m (G, K) in place (a refit that fails keeps the previous fit)."""
    for _ in range(s.shape[1] - n_min):
        res = np.linalg.norm(apply_rigid(R, t, s) - d, axis=-1)
        res = np.where(m, res, -np.inf)
        worst = res.argmax(-1)
        redo = (res.max(-1) > max_residual_m) & (m.sum(-1) > n_min)
        if not redo.any():
            return
        m2 = m.copy()
        m2[np.flatnonzero(redo), worst[redo]] = False
        redo &= _spans_plane(s, m2) & _spans_plane(d, m2)
        if not redo.any():
            return
        ri = np.flatnonzero(redo)
        Rr, tr = _fit_batch(s[ri], d[ri], m2[ri])
        fine = np.isfinite(tr).all(-1)
        ri = ri[fine]
        R[ri], t[ri], m[ri] = Rr[fine], tr[fine], m2[ri]


def fit_step_transforms(
    current_3d,
    future_3d,
    valid=None,
    *,
    min_points: int = 3,
    max_residual_m: float | None = None,
    check_collinear: bool = True,
) -> StepFit:
    """Rigid transforms from the current keypoints to those of each future step.

    Args:
        current_3d: (K, 3) current keypoints [m] (NaN = unknown).
        future_3d: (H, K, 3) predicted keypoints [m] (NaN = unknown).
        valid: optional (H, K) bool mask; NaN points are always skipped.
        min_points: fewest usable, non-collinear points for a fit (>= 3).
        max_residual_m: if set, drop the worst point of a step and refit while its residual
            [m] exceeds this and more than ``min_points`` remain (robust to one bad point).
        check_collinear: screen out collinear point sets before the batched fit; without it a
            degenerate step makes the batch fall back to step-by-step fits (same result, slower
            on such inputs, faster when the points are known to be well spread).

    Returns:
        ``StepFit``: R (H, 3, 3), t (H, 3), used (H, K), held (H,). Steps that cannot be
        fitted hold the previous step's transform (identity for the first).
    """
    cur = np.asarray(current_3d, dtype=np.float64)
    fut = np.asarray(future_3d, dtype=np.float64)
    if cur.ndim != 2 or cur.shape[-1] != 3 or fut.shape[1:] != cur.shape:
        raise ValueError(f"need current (K, 3) and future (H, K, 3), got {cur.shape}, {fut.shape}")
    H = fut.shape[0]
    n_min = max(3, min_points)
    ok = _usable_points(cur, fut, valid)
    src = np.broadcast_to(cur, fut.shape)
    good = ok.sum(-1) >= n_min
    if check_collinear:
        good &= _spans_plane(src, ok) & _spans_plane(fut, ok)

    R = np.full((H, 3, 3), np.nan)
    t = np.full((H, 3), np.nan)
    if good.any():
        gi = np.flatnonzero(good)
        s, d, m = src[gi], fut[gi], ok[gi]
        Rg, tg = _fit_batch(s, d, m)
        if max_residual_m is not None:
            _drop_worst_points(s, d, m, Rg, tg, max_residual_m, n_min)
        R[gi], t[gi] = Rg, tg
        ok[gi] = m
    fitted = np.isfinite(t).all(-1)
    # hold the last fitted transform (identity before the first)
    R_out, t_out = _hold_last(R, fitted, np.eye(3)), _hold_last(t, fitted, 0.0)
    return StepFit(R_out, t_out, ok & fitted[:, None], ~fitted)


def rotation_part(R, mode: str) -> np.ndarray:
    """The ``mode`` part (``ControlConfig.rotation``) of world-frame rotations R (N, 3, 3):
    ``full`` R itself, ``yaw`` (and ``upright``, whose targets ``upright`` corrects afterwards)
    the rotation about world z nearest to R (Frobenius), ``none`` identity."""
    R = np.asarray(R, dtype=np.float64)
    if mode == "full":
        return R
    if mode == "none":
        return np.broadcast_to(np.eye(3), R.shape).copy()
    yaw = np.arctan2(R[:, 1, 0] - R[:, 0, 1], R[:, 0, 0] + R[:, 1, 1])
    c, s = np.cos(yaw), np.sin(yaw)
    Rn = np.zeros_like(R)
    Rn[:, 0, 0], Rn[:, 0, 1], Rn[:, 1, 0], Rn[:, 1, 1], Rn[:, 2, 2] = c, -s, s, c, 1.0
    return Rn


def upright(R, reference) -> np.ndarray:
    """Orientations R (N, 3, 3) with their tilt from ``reference`` (3, 3) removed: each keeps
    its turn about world z relative to the reference, ``yaw(R_k reference^T) reference``, so its
    approach axis is the reference's."""
    R, ref = np.asarray(R, dtype=np.float64), np.asarray(reference, dtype=np.float64)
    return rotation_part(R @ ref.T, "yaw") @ ref


def constrain_rotation(R, t, current_3d, future_3d, used, mode: str):
    """Keep the ``mode`` part of each step's rotation (see ``ControlConfig.rotation``).

    R (H, 3, 3), t (H, 3) from ``fit_step_transforms``; current_3d (K, 3), future_3d (H, K, 3)
    and used (H, K) the points of the fits. ``yaw``: the rotation about world z closest to R
    (Frobenius); ``none``: identity. t is refitted as c_future - R' c_current on the centroids of
    the used points."""
    if mode == "full":
        return R, t
    Rn = rotation_part(R, mode)
    w = used.astype(np.float64)[..., None]  # (H, K, 1)
    n = w.sum(1)  # (H, 1)
    cur = np.where(w > 0, np.broadcast_to(current_3d, future_3d.shape), 0.0)
    fut = np.where(w > 0, future_3d, 0.0)
    c_cur, c_fut = cur.sum(1) / np.maximum(n, 1), fut.sum(1) / np.maximum(n, 1)
    tn = c_fut - np.einsum("hij,hj->hi", Rn, c_cur)
    # steps the fit held (no used points) hold the previous step's result, as fit_step_transforms
    return Rn, _hold_last(tn, n[:, 0] > 0, t)


def ee_targets(R, t, ee_pos, ee_R):
    """Move the current end-effector pose by each transform: (pos (H, 3), R (H, 3, 3)).

    p' = R p + t and R_ee' = R @ R_ee, with R (H, 3, 3), t (H, 3), ee_pos (3,), ee_R (3, 3).
    """
    R, t = np.asarray(R, dtype=np.float64), np.asarray(t, dtype=np.float64)
    p, Re = np.asarray(ee_pos, dtype=np.float64), np.asarray(ee_R, dtype=np.float64)
    return R @ p + t, R @ Re


def interpolate_targets(ee_pos, ee_R, target_pos, target_R, steps_per_track_step: int):
    """Targets at every control step: (pos (H*s + 1, 3), R (H*s + 1, 3, 3)), s steps per track step.

    Index c is the pose to be reached c control steps from now: 0 is the current pose, c = k*s
    is track step k; in between, position is linear and rotation geodesic (slerp).
    """
    tp, tR = np.asarray(target_pos, dtype=np.float64), np.asarray(target_R, dtype=np.float64)
    Hn, s = tp.shape[0], int(steps_per_track_step)
    P = np.concatenate([np.asarray(ee_pos, dtype=np.float64)[None], tp])
    Rk = np.concatenate([np.asarray(ee_R, dtype=np.float64)[None], tR])
    rv = matrix_to_axis_angle(Rk[1:] @ np.swapaxes(Rk[:-1], -1, -2))  # (H, 3) step rotations
    c = np.arange(Hn * s + 1)
    k0 = np.minimum(c // s, Hn - 1)
    frac = (c - k0 * s) / s
    pos = (1 - frac)[:, None] * P[k0] + frac[:, None] * P[k0 + 1]
    rot = axis_angle_to_matrix(frac[:, None] * rv[k0]) @ Rk[k0]
    return pos, rot


def _pose_action(target_pos, target_R, pos, R, gain_pos, gain_rot, cfg: ControlConfig):
    a = np.empty(target_pos.shape[:-1] + (6,))
    a[..., :3] = gain_pos * (target_pos - pos) / cfg.pos_scale
    rel = target_R @ np.swapaxes(R, -1, -2)
    a[..., 3:] = gain_rot * matrix_to_axis_angle(rel) / cfg.rot_scale
    return np.clip(a, -1.0, 1.0)
