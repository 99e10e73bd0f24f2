"""Least-squares rigid / similarity alignment of point sets (Kabsch / Umeyama), numpy float64."""

from __future__ import annotations

import numpy as np

__all__ = ["apply_rigid", "fit_rigid"]


def fit_rigid(src, dst, weights=None, with_scale=False):
    """Best rotation (and scale) mapping src onto dst: dst ~ s * R @ src + t.

    Args:
        src, dst: (..., N, 3) corresponding points [m]; leading dims are independent fits.
        weights: optional (..., N) non-negative weights (default 1).
        with_scale: also fit a uniform scale s (Umeyama).

    Points with NaN/inf in src, dst or weights, or with weight 0, are skipped.
    The reflection case is fixed, so det(R) = +1 always; coplanar points are fine.

    Returns:
        R (..., 3, 3), t (..., 3) [m], and s (...) if ``with_scale``.

    Raises:
        ValueError: if any fit has fewer than 3 usable points, or its usable points are
            collinear/coincident (rotation not unique), or a weight is negative.
    """
    src = np.asarray(src, dtype=np.float64)
    dst = np.asarray(dst, dtype=np.float64)
    if src.shape[-1] != 3 or dst.shape[-1] != 3:
        raise ValueError(
            f"src/dst must be (..., N, 3), got {tuple(src.shape)} / {tuple(dst.shape)}"
        )
    shape = tuple(np.broadcast_shapes(tuple(src.shape), tuple(dst.shape)))
    src, dst = np.broadcast_to(src, shape), np.broadcast_to(dst, shape)
    if weights is None:
        w = np.ones_like(src[..., 0])
    else:
        w = np.broadcast_to(np.asarray(weights, dtype=np.float64), shape[:-1])
        if bool((w < 0).any()):
            raise ValueError("fit_rigid: weights must be non-negative")

    ok = np.isfinite(src).all(axis=-1) & np.isfinite(dst).all(axis=-1) & np.isfinite(w) & (w > 0)
    n_ok = ok.sum(axis=-1)
    if bool((n_ok < 3).any()):
        n_bad = int((n_ok < 3).sum())
        raise ValueError(
            f"fit_rigid needs >= 3 valid (finite, positive-weight) point pairs per fit; {n_bad} "
            f"of {int(np.prod(shape[:-2]))} fits have fewer (min {int(n_ok.min())}); drop or "
            "mask those fits before calling"
        )
    zero = np.zeros_like(src)
    w = np.where(ok, w, np.zeros_like(w))
    src = np.where(ok[..., None], src, zero)
    dst = np.where(ok[..., None], dst, zero)

    W = w.sum(axis=-1)[..., None]  # (..., 1)
    mu_s = (w[..., None] * src).sum(axis=-2) / W
    mu_d = (w[..., None] * dst).sum(axis=-2) / W
    Xs = src - mu_s[..., None, :]
    Xd = dst - mu_d[..., None, :]
    H = np.swapaxes(Xs * w[..., None], -1, -2) @ Xd  # (..., 3, 3) weighted cross-covariance

    U, S, Vh = np.linalg.svd(H)
    eps = float(np.finfo(np.float64).eps)
    degenerate = S[..., 1] <= 100 * eps * S[..., 0]
    if bool(degenerate.any()):
        raise ValueError(
            f"fit_rigid: the valid points of {int(degenerate.sum())} fit(s) are collinear or "
            "coincident, so the rotation is not unique; use >= 3 non-collinear points"
        )
    d = np.sign(np.linalg.det(U) * np.linalg.det(Vh))  # -1: reflection -> flip last axis
    ones = np.ones_like(d)
    D = np.stack([ones, ones, d], axis=-1)  # (..., 3)
    V = np.swapaxes(Vh, -1, -2)
    R = (V * D[..., None, :]) @ np.swapaxes(U, -1, -2)

    if with_scale:
        var_s = (w * (Xs * Xs).sum(axis=-1)).sum(axis=-1)
        s = (S * D).sum(axis=-1) / var_s
    else:
        s = ones
    t = mu_d - s[..., None] * (R @ mu_s[..., None])[..., 0]
    return (R, t, s) if with_scale else (R, t)


def apply_rigid(R, t, points, scale=None):
    """s * R @ p + t for points (..., N, 3) with R (..., 3, 3), t (..., 3), scale (...) or None.

    All N points of a fit share its transform; leading dims broadcast (as from ``fit_rigid``).
    """
    R = np.asarray(R, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    points = np.asarray(points, dtype=np.float64)
    out = points @ np.swapaxes(R, -1, -2)
    if scale is not None:
        out = out * np.asarray(scale, dtype=np.float64)[..., None, None]
    return out + t[..., None, :]
