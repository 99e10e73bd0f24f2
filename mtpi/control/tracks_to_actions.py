"""From predicted 2D motion tracks in two calibrated views to robosuite OSC_POSE delta actions.

The pipeline of the paper's "Action Inference" (numpy, batched; no loop over points or steps):

1. ``triangulate_tracks``: the current keypoints and the predicted tracks of every view are
   triangulated together (one DLT solve), each with its mean reprojection error [px].
2. Outliers are dropped: a prediction farther than ``max_jump_px`` from the current keypoint in
   its view (the official code's rule), a 3D point whose reprojection error exceeds
   ``max_reproj_px`` (the views disagree), and, in the fit, a point whose residual after the
   rigid fit exceeds ``max_residual_m`` (an error along the epipolar line, which reprojection
   cannot see).
3. ``fit_step_transforms``: one rigid transform (Kabsch) from the *current* 3D keypoints to
   those of each future step (not chained step to step, so errors do not accumulate). A step
   with fewer than 3 usable points holds the previous step's transform.
4. ``ee_targets``: each transform moves the current end-effector pose (world frame):
   p' = R p + t, R_ee' = R R_ee.
5. ``TrackController.act``: every control step, a proportional command toward the target
   interpolated for that step (linear position, geodesic rotation), as robosuite BASIC
   OSC_POSE deltas in the base frame (whose rotation is identity in ``mtpi.sim.tasks``):
   ``a[:3] = clip(gain_pos * (p* - p) / pos_scale)``,
   ``a[3:6] = clip(gain_rot * rotvec(R* R^T) / rot_scale)``, ``a[6]`` = +1 close / -1 open.

Shapes: V views, H predicted track steps, K keypoints; pixels are (u, v) floats as in
``mtpi.geometry.camera``; world in metres; rotations are 3x3 matrices. Tracks are at
10 fps and control at 20 Hz, so track step k is reached after ``k * steps_per_track_step``
control steps.
"""

from __future__ import annotations

import time

import numpy as np

from mtpi.control.follower import Follower, Plan
from mtpi.control.geometry import (
    _project_P,
    constrain_rotation,
    ee_targets,
    fit_step_transforms,
    projection_matrices,
    smooth_tracks_3d,
)
from mtpi.control.gripper import vote_gripper
from mtpi.geometry import triangulate


class TrackController(Follower):
    """Closed-loop execution of predicted tracks.

    Usage, every ``action_horizon`` track steps::

        ctrl.plan(tracks, grasp, cameras, current_kp_2d, ee_pos, ee_R)
        while not ctrl.done:
            obs = env.step(ctrl.act(*env.eef_pose()))

    ``plan`` triangulates, fits and stores the targets (``self.last_plan``) and the stage times
    (``self.timings``: triangulate, fit, total [s]); ``act`` returns the (7,) action for the
    current control step and advances. The gripper state carries over between plans.
    """

    def plan_prediction(self, prediction, cameras, current_kp, ee_pos, ee_R) -> Plan:
        """``plan`` of a policy's ``Prediction`` (its ``tracks`` and ``grasp``)."""
        return self.plan(prediction.tracks, prediction.grasp, cameras, current_kp, ee_pos, ee_R)

    def plan(self, tracks, grasp, cameras, current_kp, ee_pos, ee_R, gripper_closed=None) -> Plan:
        """Turn predicted tracks into EE targets.

        Args:
            tracks: (V, H, K, 2) predicted pixels of the K keypoints for H future steps.
            grasp: (V, H) grasp predictions in [0, 1], or None to keep the gripper as it is.
            cameras: V cameras (see ``projection_matrices``).
            current_kp: (V, K, 2) current keypoints in each view (triangulated here, like the
                tracks), or (K, 3) current keypoints in world metres.
            ee_pos, ee_R: current end-effector pose (3,), (3, 3), world frame.
            gripper_closed: current gripper state (default: the state this controller commanded).
        """
        cfg = self.config
        t0 = time.perf_counter()
        P = projection_matrices(cameras)
        uv = np.asarray(tracks, dtype=np.float64)
        cur = np.asarray(current_kp, dtype=np.float64)
        V, H, K = uv.shape[:3]
        if uv.shape != (V, H, K, 2) or V != P.shape[0]:
            raise ValueError(f"tracks must be (V={P.shape[0]}, H, K, 2), got {uv.shape}")
        if cur.shape == (V, K, 2):
            cur_uv = cur
            uv_all = np.concatenate([cur[:, None], uv], axis=1)  # (V, 1 + H, K, 2)
        elif cur.shape == (K, 3):
            cur_uv = _project_P(P, cur)
            uv_all = uv
        else:
            raise ValueError(f"current_kp must be (V, K, 2) or (K, 3), got {cur.shape}")
        # jump gate: predictions far from the current keypoint of their view
        jump = np.linalg.norm(uv - cur_uv[:, None], axis=-1) > cfg.max_jump_px  # (V, H, K)
        ok_obs = ~jump
        if uv_all is not uv:
            ok_obs = np.concatenate([np.ones((V, 1, K), bool), ok_obs], axis=1)
        X, err = triangulate(uv_all, P, ok_obs)
        if uv_all is uv:
            cur3d = cur
        else:
            cur3d, X, cur_err, err = X[0], X[1:], err[0], err[1:]
            cur3d = np.where((cur_err <= cfg.max_reproj_px)[:, None], cur3d, np.nan)
        t1 = time.perf_counter()
        ok = err <= cfg.max_reproj_px  # NaN -> False
        R, t, used, held = fit_step_transforms(cur3d, X, ok, max_residual_m=cfg.max_residual_m)
        if cfg.smooth_degree is not None:  # smooth the points the gates kept, then refit
            X = smooth_tracks_3d(cur3d, X, used, cfg.smooth_degree)
            R, t, used, held = fit_step_transforms(
                cur3d, X, np.isfinite(X).all(-1), check_collinear=False
            )
        R, t = constrain_rotation(R, t, cur3d, X, used, cfg.rotation)
        t2 = time.perf_counter()
        tp, tR = ee_targets(R, t, ee_pos, ee_R)
        if gripper_closed is not None:
            self.gripper_closed = bool(gripper_closed)
        if grasp is None:
            closed = np.full(H, self.gripper_closed)
        else:
            closed = vote_gripper(grasp, self.gripper_closed, cfg.grasp_threshold)
        times = {"triangulate": t1 - t0, "fit": t2 - t1}
        geometry = dict(current_3d=cur3d, points_3d=X, reproj_err=err, used=used, R=R, t=t)
        return self._start(ee_pos, ee_R, tp, tR, closed, held, t0, times, **geometry)
