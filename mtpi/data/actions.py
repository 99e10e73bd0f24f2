"""End-effector actions and proprioception from stored robot episodes, for action policies.

An action at stored frame t moves the end effector from its pose at t to its pose at t+1 (one
stored frame, 1 / fps s) and sets the gripper: ``[dx, dy, dz, rx, ry, rz, grip]`` with the
position delta in metres and the rotation delta ``rotvec(R_{t+1} R_t^T)`` as axis-angle in
radians, both in the world frame (the OSC_POSE base frame, rotation identity in
``mtpi.sim.tasks``), and ``grip`` the demonstrator's command (+1 close, -1 open). The last
frame's action is zero motion with the last grip. Executed by ``mtpi.control.ActionController``.

Proprioception: ``[eef position (3) m, first two columns of the eef rotation (6), gripper
finger positions (2) m]`` = 11 numbers, from the store at training and the simulator at test.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from mtpi.core.schema import ACTION_DIM, PROPRIO_DIM
from mtpi.geometry.rotations import quat_xyzw_to_matrix

__all__ = ["ACTION_DIM", "PROPRIO_DIM", "eef_delta_actions", "episode_proprio"]


def eef_delta_actions(eef_pos: np.ndarray, eef_quat: np.ndarray, grip: np.ndarray) -> np.ndarray:
    """(T, 3) m, (T, 4) xyzw, (T,) +-1 -> (T, 7) actions as in the module doc."""
    pos = np.asarray(eef_pos, np.float64)
    rot = Rotation.from_quat(np.asarray(eef_quat, np.float64), scalar_first=False)  # xyzw
    out = np.zeros((len(pos), ACTION_DIM))
    out[:-1, :3] = pos[1:] - pos[:-1]
    out[:-1, 3:6] = (rot[1:] * rot[:-1].inv()).as_rotvec()
    out[:, 6] = np.asarray(grip, np.float64)
    return out.astype(np.float32)


def proprio_vector(eef_pos: np.ndarray, eef_R: np.ndarray, gripper_qpos: np.ndarray) -> np.ndarray:
    """(..., 3) m, (..., 3, 3), (..., 2) -> (..., 11) float32 (module doc)."""
    R = np.asarray(eef_R)
    six = np.concatenate([R[..., :, 0], R[..., :, 1]], axis=-1)
    return np.concatenate([eef_pos, six, gripper_qpos], axis=-1).astype(np.float32)


def episode_proprio(eef_pos: np.ndarray, eef_quat: np.ndarray, gripper_qpos: np.ndarray):
    """(T, 11) proprioception of a stored episode."""
    return proprio_vector(eef_pos, quat_xyzw_to_matrix(eef_quat), gripper_qpos)
