"""Least-squares rigid / similarity alignment of point sets (Kabsch / Umeyama), numpy and torch.

Functions dispatch on the type of their first array argument: torch in -> torch out,
otherwise numpy float64.
"""

from __future__ import annotations

import numpy as np
import torch

from mtpi.geometry.se3 import _is_torch, _mT, _to_backend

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
    src = _to_backend(src, src)
    dst = _to_backend(dst, src)
    xp = torch if _is_torch(src) else np
    if src.shape[-1] != 3 or dst.shape[-1] != 3:
        raise ValueError(
            f"src/dst must be (..., N, 3), got {tuple(src.shape)} / {tuple(dst.shape)}"
        )
    shape = tuple(np.broadcast_shapes(tuple(src.shape), tuple(dst.shape)))
    src, dst = xp.broadcast_to(src, shape), xp.broadcast_to(dst, shape)
    if weights is None:
        w = xp.ones_like(src[..., 0])
    else:
        w = xp.broadcast_to(_to_backend(weights, src), shape[:-1])
        if bool((w < 0).any()):
            raise ValueError("fit_rigid: weights must be non-negative")

    ok = xp.isfinite(src).all(axis=-1) & xp.isfinite(dst).all(axis=-1) & xp.isfinite(w) & (w > 0)
    n_ok = ok.sum(axis=-1)
    if bool((n_ok < 3).any()):
        n_bad = int((n_ok < 3).sum())
        raise ValueError(
            f"fit_rigid needs >= 3 valid (finite, positive-weight) point pairs per fit; {n_bad} "
            f"of {int(np.prod(shape[:-2]))} fits have fewer (min {int(n_ok.min())}); drop or "
            "mask those fits before calling"
        )
    zero = xp.zeros_like(src)
    w = xp.where(ok, w, xp.zeros_like(w))
    src = xp.where(ok[..., None], src, zero)
    dst = xp.where(ok[..., None], dst, zero)

    W = w.sum(axis=-1)[..., None]  # (..., 1)
    mu_s = (w[..., None] * src).sum(axis=-2) / W
    mu_d = (w[..., None] * dst).sum(axis=-2) / W
    Xs = src - mu_s[..., None, :]
    Xd = dst - mu_d[..., None, :]
    H = _mT(Xs * w[..., None]) @ Xd  # (..., 3, 3) weighted cross-covariance

    U, S, Vh = xp.linalg.svd(H)
    eps = float(torch.finfo(src.dtype).eps) if _is_torch(src) else float(np.finfo(np.float64).eps)
    degenerate = S[..., 1] <= 100 * eps * S[..., 0]
    if bool(degenerate.any()):
        raise ValueError(
            f"fit_rigid: the valid points of {int(degenerate.sum())} fit(s) are collinear or "
            "coincident, so the rotation is not unique; use >= 3 non-collinear points"
        )
    d = xp.sign(xp.linalg.det(U) * xp.linalg.det(Vh))  # -1: reflection -> flip last axis
    ones = xp.ones_like(d)
    D = xp.stack([ones, ones, d], axis=-1)  # (..., 3)
    V = _mT(Vh)
    R = (V * D[..., None, :]) @ _mT(U)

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
    R = _to_backend(R, R)
    t = _to_backend(t, R)
    points = _to_backend(points, R)
    out = points @ _mT(R)
    if scale is not None:
        out = out * _to_backend(scale, R)[..., None, None]
    return out + t[..., None, :]
