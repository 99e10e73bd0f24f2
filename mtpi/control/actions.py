"""Executing end-effector action chunks (Diffusion Policy, ACT) with the same low-level control
as motion tracks.

An action policy predicts per stored frame (10 fps) a pose delta and a gripper command
(``mtpi.data.actions``). ``ActionController.plan`` chains the deltas from the current pose into
one target pose per frame, ``p_k = p_{k-1} + dp_k``, ``R_k = exp(r_k) R_{k-1}``; from there on
it is the ``Follower``'s, as for tracks: per-control-step targets interpolated between frames, a
proportional OSC_POSE command aiming ``lead_steps`` ahead, the gripper per frame. The first
``execute`` frames of the chunk are executed (default: all); frames after them only keep the
command's look-ahead alive up to the last executed step instead of braking at the chunk's end.
ACT's temporal ensembling uses that (one frame executed per query); DP and ACT's chunks return
only what they execute. The control prior applies as it does to tracks, so every method runs
under the same control (``conf/control``): ``rotation`` keeps that part of each predicted step's
rotation (``yaw``: its turn about the vertical), and ``replan_at_grip_change`` ends the executed
part of a chunk just before its first gripper change.
"""

from __future__ import annotations

import time

import numpy as np

from mtpi.control.follower import Follower, Plan
from mtpi.control.geometry import rotation_part
from mtpi.geometry import axis_angle_to_matrix


def chain_deltas(actions: np.ndarray, ee_pos: np.ndarray, ee_R: np.ndarray, rotation: str = "full"):
    """(N, 7) actions from pose (3,), (3, 3) -> target positions (N, 3), rotations (N, 3, 3);
    ``rotation``: the part of each step's rotation kept (``rotation_part``)."""
    a = np.asarray(actions, np.float64)
    pos = np.asarray(ee_pos, np.float64) + np.cumsum(a[:, :3], axis=0)
    steps = rotation_part(axis_angle_to_matrix(a[:, 3:6]), rotation)
    rot, R = np.empty((len(a), 3, 3)), np.asarray(ee_R, np.float64)
    for k in range(len(a)):
        R = steps[k] @ R
        rot[k] = R
    return pos, rot


class ActionController(Follower):
    """``plan(actions, ee_pos, ee_R)`` then ``act`` until ``done``, as ``TrackController``."""

    @property
    def n_steps(self) -> int:
        if self.last_plan is None:
            return 0
        return self._until_grip_change(self._execute) * self.config.steps_per_track_step

    def plan_prediction(self, prediction, cameras, current_kp, ee_pos, ee_R) -> Plan:
        """``plan`` of a policy's ``Prediction`` (its ``actions`` and ``execute``; an action
        chunk needs no cameras or keypoints)."""
        return self.plan(prediction.actions, ee_pos, ee_R, execute=prediction.execute)

    def plan(self, actions, ee_pos, ee_R, execute: int | None = None) -> Plan:
        """(N, 7) actions from the current pose; ``execute`` of them run (None: all N)."""
        t0 = time.perf_counter()
        a = np.asarray(actions, np.float64)
        if a.ndim != 2 or a.shape[1] != 7 or not len(a):
            raise ValueError(f"actions must be (N >= 1, 7), got {a.shape}")
        self._execute = len(a) if execute is None else int(execute)
        if not 1 <= self._execute <= len(a):
            raise ValueError(f"execute must be in 1..{len(a)}, got {execute}")
        tp, tR = chain_deltas(a, ee_pos, ee_R, self.config.rotation)
        return self._start(ee_pos, ee_R, tp, tR, a[:, 6] > 0, np.zeros(len(a), bool), t0, {})
