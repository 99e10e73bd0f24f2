"""Property tests for mtpi.geometry, seeded and fast; rotations against MuJoCo's own functions."""

from __future__ import annotations

import cv2
import mujoco
import numpy as np
import pytest

from mtpi.geometry import (
    DegenerateViewsError,
    apply_rigid,
    axis_angle_to_matrix,
    camera_center,
    compose,
    fit_rigid,
    intrinsics_from_fovy,
    invert_transform,
    look_at,
    make_transform,
    matrix_to_axis_angle,
    project,
    projection_matrix,
    reprojection_errors,
    transform_points,
    triangulate,
)
from mtpi.geometry.rotations import (
    euler_to_quat_wxyz,
    matrix_to_quat_wxyz,
    matrix_to_quat_xyzw,
    quat_wxyz_about_y,
    quat_wxyz_to_matrix,
    quat_xyzw_to_matrix,
    rotate_wxyz,
    rotation_angle,
    slerp_wxyz,
)

W = H = 256
K = intrinsics_from_fovy(45.0, W, H)
TARGET = np.array([0.0, 0.0, 0.1])


def random_rotation(rng, n=None):
    r = rng.normal(size=(3,) if n is None else (n, 3))
    r = (
        r
        / np.linalg.norm(r, axis=-1, keepdims=True)
        * rng.uniform(0.1, 3.0, size=r.shape[:-1])[..., None]
    )
    return axis_angle_to_matrix(r)


def ring_cameras(n_views, radius=1.0, height=0.6):
    """cam_to_world (V, 4, 4) of cameras ~1 m from TARGET, spread around it."""
    angles = np.linspace(0.0, np.pi, n_views, endpoint=False) + 0.3
    eyes = np.stack(
        [radius * np.cos(angles), radius * np.sin(angles), np.full(n_views, height)], axis=-1
    )
    return np.stack([look_at(e, TARGET) for e in eyes])


def scene_points(rng, n=200):
    return TARGET + rng.uniform(-0.15, 0.15, size=(n, 3))


def observe(X, cams):
    uv = np.stack([project(X, K, c)[0] for c in cams])
    P = np.stack([projection_matrix(K, c) for c in cams])
    return uv, P


# ----------------------------------------------------------------------------- camera


def test_intrinsics_from_fovy():
    assert K[0, 0] == pytest.approx(0.5 * H / np.tan(np.radians(22.5)))
    assert K[0, 0] == K[1, 1]
    assert (K[0, 2], K[1, 2]) == (W / 2, H / 2)
    # A point on the upper edge of the vertical field of view lands on v = 0.
    p = np.array([0.0, -np.tan(np.radians(22.5)), 1.0])
    uv, depth = project(p, K, np.eye(4))
    np.testing.assert_allclose(uv, [W / 2, 0.0], atol=1e-9)
    assert depth == pytest.approx(1.0)


def test_project_matches_cv2():
    rng = np.random.default_rng(0)
    for _ in range(5):
        cam = look_at(TARGET + rng.normal(size=3) * 0.3 + [0.8, 0.3, 0.7], TARGET)
        X = scene_points(rng, 50)
        uv, depth = project(X, K, cam)
        w2c = invert_transform(cam)
        rvec, _ = cv2.Rodrigues(w2c[:3, :3])
        uv_cv, _ = cv2.projectPoints(X, rvec, w2c[:3, 3], K, None)
        np.testing.assert_allclose(uv, uv_cv[:, 0], atol=1e-8)
        np.testing.assert_allclose(depth, (X @ w2c[:3, :3].T + w2c[:3, 3])[:, 2], atol=1e-12)
        # P @ [X, 1] gives the same pixels
        P = projection_matrix(K, cam)
        q = np.concatenate([X, np.ones((50, 1))], axis=1) @ P.T
        np.testing.assert_allclose(q[:, :2] / q[:, 2:], uv, atol=1e-8)


def test_project_batches():
    rng = np.random.default_rng(1)
    cams = ring_cameras(3)
    X = scene_points(rng, 20)
    # batched cameras (V, 1, 4, 4) against points (V, N, 3)
    uv_b, _ = project(np.broadcast_to(X, (3, 20, 3)), K, cams[:, None])
    for v in range(3):
        np.testing.assert_allclose(uv_b[v], project(X, K, cams[v])[0], atol=1e-10)


def test_look_at_sees_target_at_image_centre():
    rng = np.random.default_rng(2)
    for _ in range(10):
        eye = rng.normal(size=3)
        target = rng.normal(size=3) * 0.2
        cam = look_at(eye, target)
        R = cam[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        uv, depth = project(target, K, cam)
        np.testing.assert_allclose(uv, [W / 2, H / 2], atol=1e-9)
        assert depth == pytest.approx(np.linalg.norm(target - eye))
        # world "up" appears towards the top of the image (smaller v)
        uv_up, _ = project(target + [0, 0, 0.05], K, cam)
        assert uv_up[1] < H / 2
    with pytest.raises(ValueError):
        look_at([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])  # looking straight down the up axis


# ----------------------------------------------------------------------------- triangulation


@pytest.mark.parametrize("n_views", [2, 3, 5])
def test_triangulate_exact_without_noise(n_views):
    rng = np.random.default_rng(10 + n_views)
    X = scene_points(rng, 300).reshape(30, 10, 3)  # arbitrary batch shape
    uv, P = observe(X, ring_cameras(n_views))
    X_hat, err = triangulate(uv, P)
    assert X_hat.shape == (30, 10, 3) and err.shape == (30, 10)
    assert np.abs(X_hat - X).max() < 1e-9
    assert err.max() < 1e-6
    np.testing.assert_allclose(reprojection_errors(X_hat, uv, P), 0.0, atol=1e-6)


def test_triangulate_noise_bounded():
    rng = np.random.default_rng(3)
    X = scene_points(rng, 2000)
    for n_views, bound in [(2, 0.01), (3, 0.008)]:
        uv, P = observe(X, ring_cameras(n_views))
        uv_noisy = uv + rng.normal(size=uv.shape)  # 1 px std
        X_hat, err = triangulate(uv_noisy, P)
        dist = np.linalg.norm(X_hat - X, axis=-1)
        assert dist.mean() < bound, (n_views, dist.mean())
        assert np.percentile(dist, 99) < 5 * bound
        assert 0.2 < np.median(err) < 1.5  # residual of the fit is on the order of the noise


def test_triangulate_matches_cv2():
    rng = np.random.default_rng(4)
    X = scene_points(rng, 200)
    uv, P = observe(X, ring_cameras(2))
    Xh_cv = cv2.triangulatePoints(P[0], P[1], uv[0].T.copy(), uv[1].T.copy())
    X_cv = (Xh_cv[:3] / Xh_cv[3]).T
    X_hat, _ = triangulate(uv, P)
    np.testing.assert_allclose(X_hat, X_cv, atol=1e-9)
    # with noise both are linear estimates of the same point: close, not identical
    uv_noisy = uv + 0.5 * rng.normal(size=uv.shape)
    Xh_cv = cv2.triangulatePoints(P[0], P[1], uv_noisy[0].T.copy(), uv_noisy[1].T.copy())
    X_cv = (Xh_cv[:3] / Xh_cv[3]).T
    X_hat, _ = triangulate(uv_noisy, P)
    assert np.linalg.norm(X_hat - X_cv, axis=-1).max() < 2e-3


def test_triangulate_point_order_invariance():
    rng = np.random.default_rng(5)
    X = scene_points(rng, 100)
    uv, P = observe(X, ring_cameras(3))
    uv = uv + rng.normal(size=uv.shape)
    perm = rng.permutation(100)
    X_a, e_a = triangulate(uv, P)
    X_b, e_b = triangulate(uv[:, perm], P)
    np.testing.assert_allclose(X_b, X_a[perm], atol=1e-12)
    np.testing.assert_allclose(e_b, e_a[perm], atol=1e-12)
    # a single point alone gives the same answer as inside the batch
    X_1, _ = triangulate(uv[:, 7:8], P)
    np.testing.assert_allclose(X_1[0], X_a[7], atol=1e-12)


def test_triangulate_nan_and_mask():
    rng = np.random.default_rng(6)
    X = scene_points(rng, 40)
    uv, P = observe(X, ring_cameras(3))
    uv_nan = uv.copy()
    uv_nan[0, :10] = np.nan  # points 0..9: two views left
    uv_nan[1, :5] = np.nan  # points 0..4: one view left -> NaN
    uv_nan[2, 39, 0] = np.nan  # a NaN in one coordinate invalidates that observation
    X_hat, err = triangulate(uv_nan, P)
    assert np.isnan(X_hat[:5]).all() and np.isnan(err[:5]).all()
    assert np.abs(X_hat[5:] - X[5:]).max() < 1e-9
    assert np.isfinite(err[5:]).all()
    # the same through an explicit mask (uv values there are garbage, must be ignored)
    valid = np.isfinite(uv_nan).all(axis=-1)
    uv_garbage = np.where(valid[..., None], uv, 1e6)
    X_mask, err_mask = triangulate(uv_garbage, P, valid=valid)
    np.testing.assert_allclose(X_mask, X_hat, atol=1e-12, equal_nan=True)
    np.testing.assert_allclose(err_mask, err, atol=1e-9, equal_nan=True)
    # reprojection error only averages the views that were used
    uv_bad_view = uv.copy()
    uv_bad_view[0] += 50.0
    _, err_used = triangulate(uv_bad_view, P, valid=np.array([False, True, True])[:, None])
    assert err_used.max() < 1e-6


def test_triangulate_batched_float32_with_a_missing_view():
    rng = np.random.default_rng(7)
    X = scene_points(rng, 100).reshape(4, 25, 3)
    uv, P = observe(X, ring_cameras(3))
    uv[1, 0, :3] = np.nan  # three points seen by two of the three views
    X_hat, err = triangulate(uv, P)
    assert X_hat.shape == (4, 25, 3) and err.shape == (4, 25)
    assert np.abs(X_hat - X).max() < 1e-9 and err.max() < 1e-6
    X_32, _ = triangulate(uv.astype(np.float32), P.astype(np.float32))  # computed in float64
    assert X_32.dtype == np.float64
    assert np.abs(X_32 - X).max() < 1e-5  # float32 pixels: ~1e-5 px at 256 px


def test_triangulate_degenerate_views_raise():
    rng = np.random.default_rng(8)
    X = scene_points(rng, 10)
    cams = ring_cameras(2)
    uv, P = observe(X, cams)
    with pytest.raises(DegenerateViewsError, match="at least 2 views"):
        triangulate(uv[:1], P[:1])
    with pytest.raises(DegenerateViewsError, match="coincide"):
        triangulate(np.stack([uv[0], uv[0]]), np.stack([P[0], P[0]]))
    # same position, different orientation: still no baseline
    rotated = cams[0] @ make_transform(axis_angle_to_matrix([0.0, 0.1, 0.0]), np.zeros(3))
    P_same_centre = np.stack([P[0], projection_matrix(K, rotated)])
    with pytest.raises(DegenerateViewsError, match="coincide"):
        triangulate(uv, P_same_centre)
    with pytest.raises(DegenerateViewsError):
        triangulate(uv, np.stack([P[0], np.zeros((3, 4))]))
    assert issubclass(DegenerateViewsError, ValueError)
    # a third view with a baseline makes a duplicated camera harmless
    cams3 = np.stack([cams[0], cams[0], cams[1]])
    uv3, P3 = observe(X, cams3)
    assert np.abs(triangulate(uv3, P3)[0] - X).max() < 1e-9


def test_triangulate_parallel_rays_give_nan():
    # a point on the line through both camera centres: both rays coincide -> depth ambiguous
    c1, c2 = np.array([1.0, 0.0, 0.5]), np.array([2.0, 0.0, 0.5])
    cams = np.stack([look_at(c1, [0, 0, 0]), look_at(c2, [0, 0, 0])])
    X = np.array([[0.0, 0.0, 0.5], [0.0, 0.1, 0.0]])
    uv, P = observe(X, cams)
    X_hat, err = triangulate(uv, P)
    assert np.isnan(X_hat[0]).all() and np.isnan(err[0])
    assert np.abs(X_hat[1] - X[1]).max() < 1e-9
    np.testing.assert_allclose(camera_center(P), np.stack([c1, c2]), atol=1e-12)


def test_triangulation_error_grows_with_extrinsics_perturbation():
    rng = np.random.default_rng(9)
    X = scene_points(rng, 500)
    cams = ring_cameras(2)
    uv, _ = observe(X, cams)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    errs3d, errs_px = [], []
    for deg in [0.0, 0.5, 1.0, 2.0]:
        # rotate camera 1 about its own centre by `deg` degrees
        dR = make_transform(axis_angle_to_matrix(axis * np.radians(deg)), np.zeros(3))
        bad = cams.copy()
        bad[1] = cams[1] @ dR
        P = np.stack([projection_matrix(K, c) for c in bad])
        X_hat, err = triangulate(uv, P)
        errs3d.append(np.linalg.norm(X_hat - X, axis=-1).mean())
        errs_px.append(err.mean())
    assert errs3d[0] < 1e-9
    assert np.all(np.diff(errs3d) > 0), errs3d
    assert np.all(np.diff(errs_px) > 0), errs_px
    assert errs3d[-1] > 0.005  # 2 degrees at ~1 m is clearly visible


# ----------------------------------------------------------------------------- rigid fit


def random_rigid_problem(rng, batch=(), n=8, scale=1.0):
    R = random_rotation(rng, None) if batch == () else random_rotation(rng, int(np.prod(batch)))
    R = R.reshape(batch + (3, 3))
    t = rng.normal(size=batch + (3,))
    src = rng.normal(size=batch + (n, 3)) * 0.1
    dst = apply_rigid(R, t, src, scale=np.full(batch, scale) if scale != 1.0 else None)
    return R, t, src, dst


def test_fit_rigid_exact_recovery():
    rng = np.random.default_rng(20)
    for _ in range(10):
        R, t, src, dst = random_rigid_problem(rng)
        R_hat, t_hat = fit_rigid(src, dst)
        np.testing.assert_allclose(R_hat, R, atol=1e-10)
        np.testing.assert_allclose(t_hat, t, atol=1e-10)
        assert np.linalg.det(R_hat) == pytest.approx(1.0)


def test_fit_rigid_batched():
    rng = np.random.default_rng(21)
    R, t, src, dst = random_rigid_problem(rng, batch=(4, 5), n=6)
    R_hat, t_hat = fit_rigid(src, dst)
    assert R_hat.shape == (4, 5, 3, 3) and t_hat.shape == (4, 5, 3)
    np.testing.assert_allclose(R_hat, R, atol=1e-10)
    np.testing.assert_allclose(t_hat, t, atol=1e-10)
    noisy = dst + rng.normal(size=dst.shape) * 0.01
    R_np, t_np = fit_rigid(src, noisy)
    # each batch element equals its own unbatched fit
    R_00, t_00 = fit_rigid(src[2, 3], noisy[2, 3])
    np.testing.assert_allclose(R_np[2, 3], R_00, atol=1e-12)
    np.testing.assert_allclose(t_np[2, 3], t_00, atol=1e-12)
    out = apply_rigid(R_np, t_np, src)
    np.testing.assert_allclose(out[2, 3], src[2, 3] @ R_00.T + t_00, atol=1e-12)


def test_fit_rigid_reflection_gives_proper_rotation():
    rng = np.random.default_rng(22)
    src = rng.normal(size=(10, 3))
    mirror = np.diag([1.0, 1.0, -1.0])
    R_true = random_rotation(rng)
    dst = src @ (R_true @ mirror).T  # an improper transform: det = -1
    R_hat, _ = fit_rigid(src, dst)
    assert np.linalg.det(R_hat) == pytest.approx(1.0)
    np.testing.assert_allclose(R_hat @ R_hat.T, np.eye(3), atol=1e-12)


def test_fit_rigid_weights_and_nan():
    rng = np.random.default_rng(23)
    R, t, src, dst = random_rigid_problem(rng, n=10)
    dst_out = dst.copy()
    dst_out[:3] += rng.normal(size=(3, 3))  # three outliers
    w = np.ones(10)
    w[:3] = 0.0
    R_w, t_w = fit_rigid(src, dst_out, weights=w)
    np.testing.assert_allclose(R_w, R, atol=1e-10)
    np.testing.assert_allclose(t_w, t, atol=1e-10)
    # non-uniform weights = repeating points
    w2 = np.array([2.0, 1, 1, 3, 1, 1, 1, 1, 1, 1])
    noisy = dst + rng.normal(size=dst.shape) * 0.01
    R_a, t_a = fit_rigid(src, noisy, weights=w2)
    reps = w2.astype(int)
    R_b, t_b = fit_rigid(np.repeat(src, reps, axis=0), np.repeat(noisy, reps, axis=0))
    np.testing.assert_allclose(R_a, R_b, atol=1e-12)
    np.testing.assert_allclose(t_a, t_b, atol=1e-12)
    # NaN points are skipped
    src_nan, dst_nan = src.copy(), dst_out.copy()
    src_nan[0, 1] = np.nan
    dst_nan[1:3] = np.nan
    dst_nan[0] = dst[0]
    R_n, t_n = fit_rigid(src_nan, dst_nan)
    np.testing.assert_allclose(R_n, R, atol=1e-10)
    np.testing.assert_allclose(t_n, t, atol=1e-10)
    with pytest.raises(ValueError, match=">= 3 valid"):
        fit_rigid(src[:4], np.concatenate([dst[:2], np.full((2, 3), np.nan)]))
    with pytest.raises(ValueError, match="collinear"):
        line = np.linspace(0, 1, 5)[:, None] * [1.0, 2.0, 3.0]
        fit_rigid(line, line + 1.0)
    with pytest.raises(ValueError, match="non-negative"):
        fit_rigid(src, dst, weights=-w)


def test_fit_rigid_order_invariance_and_coplanar():
    rng = np.random.default_rng(24)
    R, t, _, _ = random_rigid_problem(rng)
    # 5 gripper-like points on a plane
    src = np.array([[0, 0, 0], [0.04, 0, 0], [-0.04, 0, 0], [0.04, 0, 0.05], [-0.04, 0, 0.05]])
    src = src @ random_rotation(rng).T + [0.3, 0.1, 0.9]
    dst = apply_rigid(R, t, src)
    R_hat, t_hat = fit_rigid(src, dst)
    np.testing.assert_allclose(R_hat, R, atol=1e-10)
    np.testing.assert_allclose(t_hat, t, atol=1e-10)
    perm = rng.permutation(5)
    noisy = dst + rng.normal(size=dst.shape) * 1e-3
    R_a, t_a = fit_rigid(src, noisy)
    R_b, t_b = fit_rigid(src[perm], noisy[perm])
    np.testing.assert_allclose(R_a, R_b, atol=1e-12)
    np.testing.assert_allclose(t_a, t_b, atol=1e-12)


def test_fit_rigid_with_scale():
    rng = np.random.default_rng(25)
    R, t, src, dst = random_rigid_problem(rng, batch=(3,), n=7, scale=1.7)
    R_hat, t_hat, s_hat = fit_rigid(src, dst, with_scale=True)
    np.testing.assert_allclose(s_hat, 1.7, atol=1e-10)
    np.testing.assert_allclose(R_hat, R, atol=1e-10)
    np.testing.assert_allclose(t_hat, t, atol=1e-10)
    np.testing.assert_allclose(apply_rigid(R_hat, t_hat, src, scale=s_hat), dst, atol=1e-10)


# ----------------------------------------------------------------------------- SE(3)


def test_axis_angle_round_trip():
    rng = np.random.default_rng(30)
    dirs = rng.normal(size=(400, 3))
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    angles = np.concatenate(
        [
            rng.uniform(0, np.pi - 1e-3, 200),
            10.0 ** rng.uniform(-12, -1, 100),  # small
            np.pi - 10.0 ** rng.uniform(-9, -3, 100),  # near pi
        ]
    )
    r = dirs * angles[:, None]
    r = np.concatenate([r, np.zeros((1, 3))])
    R_np = axis_angle_to_matrix(r)
    np.testing.assert_allclose(R_np[:-1], cv2_rodrigues(r[:-1]), atol=1e-12)
    np.testing.assert_allclose(
        R_np @ np.swapaxes(R_np, -1, -2), np.broadcast_to(np.eye(3), R_np.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R_np), 1.0, atol=1e-12)
    r_np = matrix_to_axis_angle(R_np)
    np.testing.assert_allclose(r_np, r, atol=1e-8, rtol=1e-8)  # angles < pi: unique
    np.testing.assert_allclose(r_np[200:301], r[200:301], rtol=1e-9, atol=1e-20)  # tiny angles
    # exactly pi: either sign of the axis is fine, the matrix must round-trip
    r_pi = dirs[:5] * np.pi
    R_pi = axis_angle_to_matrix(r_pi)
    np.testing.assert_allclose(axis_angle_to_matrix(matrix_to_axis_angle(R_pi)), R_pi, atol=1e-9)
    # batch shapes are kept
    assert axis_angle_to_matrix(np.zeros((2, 3, 3))).shape == (2, 3, 3, 3)
    assert matrix_to_axis_angle(np.broadcast_to(np.eye(3), (2, 4, 3, 3))).shape == (2, 4, 3)


def cv2_rodrigues(r: np.ndarray) -> np.ndarray:
    return np.stack([cv2.Rodrigues(v)[0] for v in r])


def test_transforms_invert_compose_identity():
    rng = np.random.default_rng(31)
    R = random_rotation(rng, 6).reshape(2, 3, 3, 3)
    t = rng.normal(size=(2, 3, 3))
    T = make_transform(R, t)
    assert T.shape == (2, 3, 4, 4)
    np.testing.assert_allclose(T[..., 3, :], np.broadcast_to([0, 0, 0, 1.0], (2, 3, 4)))
    eye = np.broadcast_to(np.eye(4), T.shape)
    np.testing.assert_allclose(compose(invert_transform(T), T), eye, atol=1e-12)
    np.testing.assert_allclose(compose(T, invert_transform(T)), eye, atol=1e-12)
    np.testing.assert_allclose(invert_transform(T), np.linalg.inv(T), atol=1e-12)
    T2 = make_transform(random_rotation(rng, 6).reshape(2, 3, 3, 3), rng.normal(size=(2, 3, 3)))
    np.testing.assert_allclose(
        invert_transform(compose(T, T2)),
        compose(invert_transform(T2), invert_transform(T)),
        atol=1e-12,
    )
    # points: compose applies right-to-left
    pts = rng.normal(size=(2, 3, 7, 3))
    np.testing.assert_allclose(
        transform_points(compose(T, T2), pts),
        transform_points(T, transform_points(T2, pts)),
        atol=1e-12,
    )
    np.testing.assert_allclose(transform_points(T, pts), apply_rigid(R, t, pts), atol=1e-12)
    # one rotation broadcasts against many translations
    T_b = make_transform(R[0, 0], t.reshape(6, 3))
    assert T_b.shape == (6, 4, 4) and (T_b[:, :3, :3] == R[0, 0]).all()
    np.testing.assert_array_equal(T_b[:, :3, 3], t.reshape(6, 3))


# ----------------------------------------------------------------------------- rotations vs MuJoCo


def random_quats_wxyz(rng, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def mj_quat2mat(q: np.ndarray) -> np.ndarray:
    out = np.zeros(9)
    mujoco.mju_quat2Mat(out, q)
    return out.reshape(3, 3)


def mj_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


def mj_axis_angle(axis, angle: float) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_axisAngle2Quat(out, np.asarray(axis, dtype=np.float64), angle)
    return out


def mj_rotvec(q: np.ndarray) -> np.ndarray:
    """Rotation vector of a wxyz quaternion (its angular velocity over 1 s)."""
    out = np.zeros(3)
    mujoco.mju_quat2Vel(out, q, 1.0)
    return out


def same_rotation(q: np.ndarray, p: np.ndarray, atol: float = 1e-12) -> None:
    """q and p (4,) are the same rotation (q = +-p)."""
    assert min(np.abs(q - p).max(), np.abs(q + p).max()) < atol, (q, p)


def test_wxyz_quaternions_match_mujoco():
    rng = np.random.default_rng(40)
    for q in random_quats_wxyz(rng, 50):
        R = mj_quat2mat(q)
        np.testing.assert_allclose(quat_wxyz_to_matrix(q), R, atol=1e-12)
        same_rotation(matrix_to_quat_wxyz(R), q)
        mj_q = np.zeros(4)
        mujoco.mju_mat2Quat(mj_q, R.ravel())
        same_rotation(matrix_to_quat_wxyz(R), mj_q)
        v, turned = rng.normal(size=3), np.zeros(3)
        mujoco.mju_rotVecQuat(turned, v, q)
        np.testing.assert_allclose(rotate_wxyz(q, v), turned, atol=1e-12)
        np.testing.assert_allclose(matrix_to_axis_angle(R), mj_rotvec(q), atol=1e-9)
        assert rotation_angle(R) == pytest.approx(np.linalg.norm(mj_rotvec(q)), abs=1e-9)
        # the store's xyzw is the same quaternion, scalar last
        xyzw = matrix_to_quat_xyzw(R)
        np.testing.assert_array_equal(xyzw, np.roll(matrix_to_quat_wxyz(R), -1))
        np.testing.assert_allclose(quat_xyzw_to_matrix(xyzw), R, atol=1e-12)
    # products: rotating by a then b is the matrix product (MuJoCo's q_b * q_a)
    a, b = random_quats_wxyz(rng, 2)
    same_rotation(matrix_to_quat_wxyz(mj_quat2mat(b) @ mj_quat2mat(a)), mj_mul(b, a))


def test_euler_and_rotation_about_y_match_mujoco():
    rng = np.random.default_rng(41)
    for _ in range(20):
        angles = rng.uniform(-180.0, 180.0, size=3)
        mj_q = np.zeros(4)
        mujoco.mju_euler2Quat(mj_q, np.radians(angles), "XYZ")  # upper case: extrinsic
        same_rotation(euler_to_quat_wxyz("xyz", angles, degrees=True), mj_q)  # scipy: lower
        yaw = rng.uniform(-np.pi, np.pi)
        same_rotation(euler_to_quat_wxyz("z", yaw), mj_axis_angle([0, 0, 1], yaw))
        a = rng.uniform(-np.pi, np.pi)
        np.testing.assert_allclose(quat_wxyz_about_y(a), mj_axis_angle([0, 1, 0], a), atol=1e-15)


def test_slerp_follows_the_geodesic_mujoco_computes():
    """slerp(q0, q1, a) = q0 * exp(a * log(q0^-1 q1)) on the shorter arc, with MuJoCo's
    quaternion product, inverse, log (quat2Vel) and exp (axisAngle2Quat)."""
    rng = np.random.default_rng(42)
    q0s, q1s = random_quats_wxyz(rng, 30), random_quats_wxyz(rng, 30)
    close = q0s[:5] + 1e-3 * rng.normal(size=(5, 4))  # the normalised-lerp branch
    q1s[:5] = close / np.linalg.norm(close, axis=-1, keepdims=True)
    for q0, q1 in zip(q0s, q1s, strict=True):
        inv = np.zeros(4)
        mujoco.mju_negQuat(inv, q0)
        rv = mj_rotvec(mj_mul(inv, q1))  # the shorter arc: angle <= pi
        angle = np.linalg.norm(rv)
        same_rotation(slerp_wxyz(q0, q1, 0.0), q0)
        same_rotation(slerp_wxyz(q0, q1, 1.0), q1)
        for a in (0.25, 0.5, 0.9):
            want = mj_mul(q0, mj_axis_angle(rv / max(angle, 1e-300), a * angle))
            tol = 1e-12 if angle > 0.1 else 1e-6  # the lerp branch is exact only to ~angle^3
            same_rotation(slerp_wxyz(q0, q1, a), want, atol=tol)
            same_rotation(slerp_wxyz(q0, -q1, a), want, atol=tol)  # -q1 is the same rotation
