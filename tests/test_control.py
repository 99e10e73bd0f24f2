"""Tests for mtpi.control: tracks -> triangulation -> rigid fits -> EE targets -> OSC actions."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")


import numpy as np
import pytest

from mtpi.control import (
    ControlConfig,
    TrackController,
    ee_targets,
    fit_step_transforms,
    geometry,
    grip_command,
    triangulate_tracks,
    vote_gripper,
)
from mtpi.geometry import (
    axis_angle_to_matrix,
    camera_center,
    compose,
    intrinsics_from_fovy,
    look_at,
    make_transform,
    matrix_to_axis_angle,
    project,
    projection_matrix,
)

W = H_IMG = 128
K_CAM = intrinsics_from_fovy(38.0, W, H_IMG)
TARGET = np.array([-0.04, 0.0, 0.95])
CAMS = [
    (K_CAM, look_at(np.array([0.55, 0.42, 1.30]), TARGET)),
    (K_CAM, look_at(np.array([0.55, -0.42, 1.30]), TARGET)),
]
CENTER = np.array([-0.10, 0.0, 1.03])
# gripper-like, coplanar: [anchor, a1, a2, b1, b2] in the gripper's x = 0 plane
KP_LOCAL = np.array(
    [
        [0.0, 0.0, 0.025],
        [0.0, 0.03, 0.013],
        [0.0, 0.03, -0.03],
        [0.0, -0.03, 0.013],
        [0.0, -0.03, -0.03],
    ]
)
EE_POS = CENTER + np.array([0.0, 0.0, -0.02])
EE_R = axis_angle_to_matrix(np.array([np.pi, 0.0, 0.0]))  # pointing down, like the Panda


def rot_err_deg(Ra, Rb):
    return np.rad2deg(np.linalg.norm(matrix_to_axis_angle(Ra @ np.swapaxes(Rb, -1, -2)), axis=-1))


def project_views(X, cams=CAMS):
    """(..., 3) world -> (V, ..., 2) pixels."""
    return np.stack([project(X, K, T)[0] for K, T in cams])


def random_motion(rng, n=16):
    """A random walk of rigid motions about CENTER: (R (n, 3, 3), t (n, 3)), X' = R X + t."""
    rv = np.cumsum(rng.normal(scale=0.03, size=(n, 3)), axis=0)  # ~0.5 rad over 16 steps
    dp = np.cumsum(rng.normal(scale=0.006, size=(n, 3)), axis=0)  # a few cm
    R = axis_angle_to_matrix(rv)
    t = CENTER + dp - R @ CENTER
    return R, t


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(0)
    kp = CENTER + KP_LOCAL
    R, t = random_motion(rng)
    fut = kp @ np.swapaxes(R, -1, -2) + t[:, None]  # (H, K, 3)
    return kp, R, t, fut


# ----------------------------------------------------------------------------- geometry


# The per-step stage on its own: these motions are random walks, not smooth in time.
RAW = ControlConfig(smooth_degree=None)


def test_exact_recovery_and_ee_targets(scene):
    kp, R_gt, t_gt, fut = scene
    X0, e0 = triangulate_tracks(project_views(kp), CAMS)
    X, err = triangulate_tracks(project_views(fut), CAMS)
    assert X.shape == fut.shape and err.shape == fut.shape[:2]
    assert np.abs(X - fut).max() < 1e-9 and np.nanmax(err) < 1e-6
    R, t, used, held = fit_step_transforms(X0, X, err < 10.0)
    assert np.abs(R - R_gt).max() < 1e-6 and np.abs(t - t_gt).max() < 1e-6
    assert used.all() and not held.any()

    pos, Re = ee_targets(R, t, EE_POS, EE_R)
    T_gt = compose(make_transform(R_gt, t_gt), make_transform(EE_R, EE_POS))  # (H, 4, 4)
    assert np.abs(pos - T_gt[:, :3, 3]).max() < 1e-6
    assert np.abs(Re - T_gt[:, :3, :3]).max() < 1e-6


def test_noise_1px(scene):
    """1 px (std per coordinate) noise on every current and predicted pixel.

    At 128 px and ~1 m, 1 px is ~5 mm, and the 5 points span only 6 cm: the EE position error
    is ~0.5 cm on average (95th percentile ~1 cm), the rotation is much noisier (~11 deg mean).
    """
    kp, R_gt, t_gt, fut = scene
    rng = np.random.default_rng(1)
    pos_gt, R_ee_gt = ee_targets(R_gt, t_gt, EE_POS, EE_R)
    errs, rots = [], []
    for _ in range(50):
        cur2d = project_views(kp) + rng.normal(size=(2, 5, 2))
        tracks = project_views(fut) + rng.normal(size=(2, 16, 5, 2))
        plan = TrackController(RAW).plan(tracks, None, CAMS, cur2d, EE_POS, EE_R)
        errs.append(np.linalg.norm(plan.target_pos - pos_gt, axis=-1))
        rots.append(rot_err_deg(plan.target_R, R_ee_gt))
    e, r = np.concatenate(errs) * 100, np.concatenate(rots)
    print(
        f"1 px noise, {e.size} steps: EE position error mean {e.mean():.2f} cm, p90 "
        f"{np.percentile(e, 90):.2f}, max {e.max():.2f}; rotation mean {r.mean():.1f} deg, "
        f"p90 {np.percentile(r, 90):.1f}"
    )
    assert e.mean() < 1.0 and np.percentile(e, 90) < 1.0 and e.max() < 2.5


def test_yaw_mode_keeps_the_turn_about_vertical_and_never_tilts():
    """rotation=yaw: an exact yaw + translation motion is recovered exactly; under 1 px noise
    the gripper's approach axis stays vertical (full mode tilts it ~10 deg) and the positions
    stay as accurate as the full fit."""
    kp = CENTER + KP_LOCAL
    yaw = np.deg2rad(np.linspace(1.5, 24, 16))
    R_gt = axis_angle_to_matrix(np.stack([np.zeros(16), np.zeros(16), yaw], -1))
    t_gt = CENTER + np.linspace(0, 0.06, 16)[:, None] * [1.0, -0.5, 0.3] - R_gt @ CENTER
    fut = kp @ np.swapaxes(R_gt, -1, -2) + t_gt[:, None]
    pos_gt, R_ee_gt = ee_targets(R_gt, t_gt, EE_POS, EE_R)
    yaw_cfg = ControlConfig(smooth_degree=None, rotation="yaw")
    exact = TrackController(yaw_cfg).plan(
        project_views(fut), None, CAMS, project_views(kp), EE_POS, EE_R
    )
    assert np.abs(exact.target_pos - pos_gt).max() < 1e-6
    assert rot_err_deg(exact.target_R, R_ee_gt).max() < 1e-4
    rng = np.random.default_rng(2)
    tilt, pos_err = {"full": [], "yaw": []}, {"full": [], "yaw": []}
    for _ in range(30):
        cur2d = project_views(kp) + rng.normal(size=(2, 5, 2))
        tracks = project_views(fut) + rng.normal(size=(2, 16, 5, 2))
        for mode in tilt:
            cfg = ControlConfig(smooth_degree=None, rotation=mode)
            plan = TrackController(cfg).plan(tracks, None, CAMS, cur2d, EE_POS, EE_R)
            tilt[mode].append(
                np.degrees(np.arccos(np.clip(plan.target_R[:, :, 2] @ EE_R[:, 2], -1, 1)))
            )
            pos_err[mode].append(np.linalg.norm(plan.target_pos - pos_gt, axis=-1))
    tilt = {m: np.concatenate(v) for m, v in tilt.items()}
    pos_err = {m: np.concatenate(v).mean() for m, v in pos_err.items()}
    print(
        f"1 px noise: tilt full {tilt['full'].mean():.1f} deg, yaw {tilt['yaw'].max():.1e} deg; "
        f"position error full {100 * pos_err['full']:.2f} cm, yaw {100 * pos_err['yaw']:.2f} cm"
    )
    assert tilt["yaw"].max() < 1e-6 and tilt["full"].mean() > 3.0
    assert pos_err["yaw"] < 1.2 * pos_err["full"]
    none = TrackController(ControlConfig(smooth_degree=None, rotation="none")).plan(
        project_views(fut), None, CAMS, project_views(kp), EE_POS, EE_R
    )
    assert np.abs(none.target_R - EE_R).max() < 1e-12
    with pytest.raises(ValueError, match="rotation must be one of"):
        ControlConfig(rotation="roll")


def _epipolar_direction(X, cams=CAMS):
    """Unit direction of the epipolar line of view 0's ray through X, in view 1, at X."""
    C0 = camera_center(projection_matrix(*cams[0]))
    a = project(X, *cams[1])[0]
    b = project(X + 0.01 * (X - C0) / np.linalg.norm(X - C0), *cams[1])[0]
    return (b - a) / np.linalg.norm(b - a)


@pytest.mark.parametrize("along_epipolar", [False, True])
def test_outlier_rejected(scene, along_epipolar):
    kp, R_gt, t_gt, fut = scene
    tracks = project_views(fut)
    h, k = 5, 2
    d = _epipolar_direction(fut[h, k])
    if not along_epipolar:
        d = np.array([-d[1], d[0]])  # across the epipolar line: the views disagree
    tracks[1, h, k] += 50.0 * d
    ctl = TrackController(RAW)
    plan = ctl.plan(tracks, None, CAMS, project_views(kp), EE_POS, EE_R)
    if along_epipolar:  # consistent views, wrong depth: caught by the fit residual
        assert plan.reproj_err[h, k] < 1.0
        assert np.linalg.norm(plan.points_3d[h, k] - fut[h, k]) > 0.03
    else:  # caught by the reprojection test
        assert plan.reproj_err[h, k] > ctl.config.max_reproj_px
    assert not plan.used[h, k] and plan.used.sum() == 16 * 5 - 1
    assert np.abs(plan.R - R_gt).max() < 1e-6 and np.abs(plan.t - t_gt).max() < 1e-6
    # without the residual gate an along-epipolar outlier corrupts the fit
    if along_epipolar:
        fit = fit_step_transforms(plan.current_3d, plan.points_3d, plan.reproj_err < 10.0)
        assert np.abs(fit.t[h] - t_gt[h]).max() > 1e-3


def test_jump_gate_and_hold(scene):
    kp, R_gt, t_gt, fut = scene
    tracks = project_views(fut)
    tracks[0, 3, 4] += 120.0  # > max_jump_px from the current keypoint
    tracks[:, 0, :3] = np.nan  # step 0: only 2 points -> identity
    tracks[:, 7, 1:] = np.nan  # step 7: 1 point -> holds step 6
    plan = TrackController(RAW).plan(tracks, None, CAMS, project_views(kp), EE_POS, EE_R)
    assert np.isnan(plan.points_3d[3, 4]).all() and not plan.used[3, 4]
    assert list(np.flatnonzero(plan.held)) == [0, 7]
    assert np.allclose(plan.R[0], np.eye(3)) and np.allclose(plan.t[0], 0.0)
    assert np.allclose(plan.R[7], R_gt[6]) and np.allclose(plan.t[7], t_gt[6])
    assert np.abs(plan.t[1:7] - t_gt[1:7]).max() < 1e-6
    # the 3D current-keypoint input gives the same plan
    plan3 = TrackController(RAW).plan(tracks, None, CAMS, kp, EE_POS, EE_R)
    assert np.allclose(plan3.target_pos, plan.target_pos, atol=1e-9)


def test_reach_gate_holds_a_plan_aimed_out_of_reach(scene):
    """A plan one of whose targets lies beyond ``max_reach_m`` from the gripper holds the start
    pose and gripper (every control step aims there); a plan within reach is the ungated one."""
    kp, R_gt, t_gt, fut = scene
    far = fut.copy()
    far[-1] += np.array([-0.30, 0.0, -0.20])  # the last step 36 cm away: the rest a few cm
    views = project_views(kp)
    free = TrackController(RAW).plan(project_views(far), None, CAMS, views, EE_POS, EE_R)
    reach = float(np.linalg.norm(free.target_pos - EE_POS, axis=-1).max()) - 0.01
    gated = ControlConfig(smooth_degree=None, max_reach_m=reach)
    ctl = TrackController(gated, gripper_closed=True)
    plan = ctl.plan(project_views(far), np.ones((2, 16)) * 0.0, CAMS, views, EE_POS, EE_R)
    assert plan.out_of_reach and not free.out_of_reach
    assert np.allclose(plan.ctrl_pos, EE_POS) and np.allclose(plan.ctrl_R, EE_R)
    assert plan.closed.all()  # the "open" vote is not followed either
    assert np.allclose(ctl.act(EE_POS, EE_R)[:6], 0.0)
    near = TrackController(gated).plan(project_views(fut), None, CAMS, views, EE_POS, EE_R)
    ungated = TrackController(RAW).plan(project_views(fut), None, CAMS, views, EE_POS, EE_R)
    assert not near.out_of_reach and np.allclose(near.ctrl_pos, ungated.ctrl_pos)
    with pytest.raises(ValueError, match="max_reach_m"):
        ControlConfig(max_reach_m=0.0)


def deltas_to_actions(target_pos, target_R, ee_pos, ee_R, grip=None, config=None) -> np.ndarray:
    """Open-loop chunk of OSC_POSE delta actions (N, 7), N = action_horizon * steps_per_track_step.

    Each action is the step between consecutive interpolated targets (``interpolate_targets``):
    ``[dp / pos_scale, rotvec(R_{c+1} R_c^T) / rot_scale, grip]``, clipped to [-1, 1]. ``grip``:
    (H,) bool closed state per track step (None: open). This assumes the robot reaches every
    setpoint; robosuite's OSC lags behind open-loop deltas, which is why ``TrackController``
    closes the loop: here it checks the interpolation and the action scaling."""
    cfg = config or ControlConfig()
    s = cfg.steps_per_track_step
    pos, rot = geometry.interpolate_targets(ee_pos, ee_R, target_pos, target_R, s)
    n = min(cfg.action_horizon, len(np.asarray(target_pos))) * s
    out = np.empty((n, 7))
    out[:, :6] = geometry._pose_action(
        pos[1 : n + 1], rot[1 : n + 1], pos[:n], rot[:n], 1.0, 1.0, cfg
    )
    closed = np.zeros(len(np.asarray(target_pos)), bool) if grip is None else np.asarray(grip, bool)
    out[:, 6] = grip_command(closed[np.arange(n) // s])
    return out


def test_open_loop_deltas_reach_target(scene):
    kp, R_gt, t_gt, fut = scene
    cfg = ControlConfig(action_horizon=4)
    pos, Re = ee_targets(R_gt * 1.0, t_gt, EE_POS, EE_R)
    pos = EE_POS + 0.1 * (pos - EE_POS)  # keep the deltas inside [-1, 1]
    a = deltas_to_actions(pos, Re, EE_POS, EE_R, grip=np.arange(16) >= 3, config=cfg)
    assert a.shape == (8, 7) and np.abs(a).max() <= 1.0
    assert np.allclose(EE_POS + a[:, :3].sum(0) * cfg.pos_scale, pos[3])
    Rc = EE_R
    for ai in a:
        Rc = axis_angle_to_matrix(ai[3:6] * cfg.rot_scale) @ Rc
    assert rot_err_deg(Rc, Re[3]) < 1e-6
    assert list(a[:, 6]) == [-1.0] * 6 + [1.0] * 2


# ----------------------------------------------------------------------------- gripper


@pytest.mark.parametrize(
    ("closed", "votes", "expected"),
    [
        (False, (0.0, 0.0), False),
        (False, (0.9, 0.1), False),
        (False, (0.1, 0.9), False),
        (False, (0.9, 0.9), True),
        (True, (0.9, 0.9), True),
        (True, (0.9, 0.1), True),
        (True, (0.1, 0.9), True),
        (True, (0.1, 0.1), False),
    ],
)
def test_vote_truth_table(closed, votes, expected):
    out = vote_gripper(np.array(votes)[:, None], closed)
    assert out.shape == (1,) and bool(out[0]) is expected


def test_vote_sequence():
    g = np.array([[0.9, 0.9, 0.9, 0.2, 0.1, 0.8], [0.1, 0.9, 0.6, 0.8, 0.3, 0.7]])
    assert vote_gripper(g, False).tolist() == [False, True, True, True, False, True]
    assert vote_gripper(g, True).tolist() == [True, True, True, True, False, True]
    # a view without a prediction (NaN) does not vote; no votes at all holds the state
    g2 = np.array([[0.9, np.nan], [np.nan, np.nan]])
    assert vote_gripper(g2, False).tolist() == [True, True]
    assert grip_command([True, False]).tolist() == [1.0, -1.0]


# ----------------------------------------------------------------------------- simulation


@pytest.fixture(scope="module")
def lift_env():
    from mtpi.sim.tasks import make_env

    env = make_env("lift", "robot")
    yield env
    env.close()


def _gt_motion(k, n, p0, direction, dist, yaw):
    """Rigid motion at track step k of n: translate by dist * direction, yaw about the EE."""
    s = min(k / n, 1.0)
    R = axis_angle_to_matrix(np.array([0.0, 0.0, yaw * s]))
    return R, p0 + s * dist * direction - R @ p0


def _run_closed_loop(env, dist, n, yaw, direction, cfg, H=16):
    """Oracle tracks of a known motion, replanned every action_horizon steps; returns errors."""
    from mtpi.sim.cameras import camera_params

    env.reset(seed=0)
    cams = [
        camera_params(env.mj_model, env.mj_data, c, W, H_IMG) for c in ("cam_left", "cam_right")
    ]
    p0, R0 = env.eef_pose()
    kp0 = env.keypoints_3d()
    ctl = TrackController(cfg)
    grips, track_err, k_done = [], [], 0
    while k_done < n:
        Rs, ts = zip(
            *(
                _gt_motion(k, n, p0, direction, dist, yaw)
                for k in range(k_done + 1, k_done + H + 1)
            ),
            strict=True,
        )
        fut = kp0 @ np.swapaxes(np.stack(Rs), -1, -2) + np.stack(ts)[:, None]
        tracks = np.stack([project(fut, c.K_array(), c.cam_to_world_array())[0] for c in cams])
        cur = np.stack(
            [project(env.keypoints_3d(), c.K_array(), c.cam_to_world_array())[0] for c in cams]
        )
        ctl.plan(tracks, np.zeros((2, H)), cams, cur, *env.eef_pose())
        while not ctl.done:
            a = ctl.act(*env.eef_pose())
            grips.append(a[6])
            env.step(a)
            R, t = _gt_motion(
                k_done + ctl.step / cfg.steps_per_track_step, n, p0, direction, dist, yaw
            )
            track_err.append(np.linalg.norm(env.eef_pose()[0] - (R @ p0 + t)))
        k_done += cfg.action_horizon
    R, t = _gt_motion(n, n, p0, direction, dist, yaw)
    pos, Re = env.eef_pose()
    return (
        np.linalg.norm(pos - (R @ p0 + t)),
        rot_err_deg(Re, R @ R0),
        max(track_err),
        np.array(grips),
    )


@pytest.mark.parametrize(
    ("dist", "n", "label"), [(0.08, 16, "8 cm / 1.6 s"), (0.12, 8, "12 cm / 0.8 s = 0.15 m/s")]
)
def test_closed_loop_in_sim(lift_env, dist, n, label):
    direction = np.array([1.0, 1.0, 0.5]) / 1.5
    cfg = ControlConfig()
    pe, re, te, grips = _run_closed_loop(lift_env, dist, n, np.deg2rad(20.0), direction, cfg)
    print(f"{label} + 20 deg yaw: final {pe * 100:.2f} cm, {re:.2f} deg; max lag {te * 100:.2f} cm")
    assert pe < 0.01 and re < 5.0
    assert te < 0.015
    assert np.all(grips == -1.0)


def _smooth_scene(rng):
    """A smooth motion (quadratic in time, with a yaw) of the gripper points over 16 steps."""
    s = np.arange(1, 17) / 16
    R = axis_angle_to_matrix(np.outer(0.3 * s, [0.0, 0.0, 1.0]))
    t = CENTER + np.outer(0.08 * s - 0.03 * s**2, [1.0, 0.5, -0.3]) - R @ CENTER
    kp = CENTER + KP_LOCAL
    return kp, R, t, kp @ np.swapaxes(R, -1, -2) + t[:, None]


def test_smoothing_reduces_noise_on_smooth_motion():
    rng = np.random.default_rng(3)
    kp, R_gt, t_gt, fut = _smooth_scene(rng)
    pos_gt, _ = ee_targets(R_gt, t_gt, EE_POS, EE_R)
    err = {}
    for name, cfg in (("raw", RAW), ("smooth", ControlConfig(smooth_degree=3))):
        noise = np.random.default_rng(4)
        e = []
        for _ in range(30):
            cur2d = project_views(kp) + noise.normal(size=(2, 5, 2))
            tracks = project_views(fut) + noise.normal(size=(2, 16, 5, 2))
            plan = TrackController(cfg).plan(tracks, None, CAMS, cur2d, EE_POS, EE_R)
            e.append(np.linalg.norm(plan.target_pos - pos_gt, axis=-1))
        err[name] = float(np.mean(e))
    print(
        f"1 px noise, smooth motion: EE error raw {err['raw'] * 100:.2f} cm, smoothed {err['smooth'] * 100:.2f} cm"
    )
    assert err["smooth"] < 0.8 * err["raw"]
    # without noise the smoothed plan is exact: the motion is within the polynomial's reach
    plan = TrackController(ControlConfig(smooth_degree=3)).plan(
        project_views(fut), None, CAMS, project_views(kp), EE_POS, EE_R
    )
    assert np.abs(plan.target_pos - pos_gt).max() < 2e-3


def test_smoothing_after_outlier_gates():
    """An along-epipolar outlier is dropped before smoothing, so it cannot bend the track."""
    kp, R_gt, t_gt, fut = _smooth_scene(np.random.default_rng(5))
    tracks = project_views(fut)
    h, k = 5, 2
    tracks[1, h, k] += 50.0 * _epipolar_direction(fut[h, k])
    plan = TrackController(ControlConfig(smooth_degree=3)).plan(
        tracks, None, CAMS, project_views(kp), EE_POS, EE_R
    )
    assert np.abs(plan.t - t_gt).max() < 2e-3


def test_smoothing_holds_a_gated_tail_instead_of_extrapolating():
    """Predictions that leave the jump gate from step ``cut`` on (both views): the plan follows
    the kept steps and then holds the last of them; the smoothing polynomial is not run past
    its data (it used to put those targets a median 0.67 m, at worst 18 m, away)."""
    kp, R_gt, t_gt, fut = _smooth_scene(np.random.default_rng(0))
    pos_gt, _ = ee_targets(R_gt, t_gt, EE_POS, EE_R)
    noise = np.random.default_rng(1)
    for cut in (5, 8, 11):
        tracks = project_views(fut) + noise.normal(size=(2, 16, 5, 2))
        tracks[:, cut:] += 500.0
        plan = TrackController(ControlConfig()).plan(
            tracks, None, CAMS, project_views(kp), EE_POS, EE_R
        )
        assert plan.held[cut:].all() and not plan.held[:cut].any()
        assert np.abs(plan.target_pos[cut:] - plan.target_pos[cut - 1]).max() < 1e-9
        assert np.linalg.norm(plan.target_pos[:cut] - pos_gt[:cut], axis=-1).max() < 0.01


# ----------------------------------------------------------------------------- timing


def test_replan_at_grip_change_ends_the_chunk_before_the_grasp():
    """The chunk stops just before the first step whose gripper state differs from the state at
    planning time (so the grasp is decided again from a new image); a change at the first step,
    or no change, runs the whole action horizon."""
    kp = CENTER + KP_LOCAL
    tracks = np.repeat(project_views(kp)[:, None], 16, axis=1)  # (V, 16, K, 2): stay still
    grasp = np.zeros((2, 16))
    grasp[:, 3:] = 1.0  # close from track step 4 on
    cfg = ControlConfig(replan_at_grip_change=True)
    ctl = TrackController(cfg)
    ctl.plan(tracks, grasp, CAMS, project_views(kp), EE_POS, EE_R)
    assert ctl.n_steps == 3 * cfg.steps_per_track_step
    actions = [ctl.act(EE_POS, EE_R) for _ in range(ctl.n_steps)]
    assert ctl.done and all(a[6] == -1.0 for a in actions)  # still open when it replans
    ctl.plan(tracks, np.ones((2, 16)), CAMS, project_views(kp), EE_POS, EE_R)  # close now
    assert ctl.n_steps == cfg.action_horizon * cfg.steps_per_track_step
    assert ctl.act(EE_POS, EE_R)[6] == 1.0
    off = TrackController(ControlConfig())
    off.plan(tracks, grasp, CAMS, project_views(kp), EE_POS, EE_R)
    assert off.n_steps == cfg.action_horizon * cfg.steps_per_track_step
